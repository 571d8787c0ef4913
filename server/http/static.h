/*
 * static.h - the plotting page: files of the --web folder served at /.
 *
 * GET and HEAD only. "/" (and any folder) answers its index.html; there are
 * no directory listings. Paths with "." or ".." segments (MHD has already
 * percent-decoded them, so "%2e%2e" is caught too), hidden files, backslashes
 * and anything that resolves (through symlinks) outside the folder answer
 * 404. Content types come from a fixed table by extension.
 */
#ifndef QCD_STATIC_H
#define QCD_STATIC_H

#include "http.h"

typedef struct qcd_static qcd_static;

/* root need not exist yet (then every path is 404). Never NULL except on
 * allocation failure. */
qcd_static *qcd_static_open(const char *root);
void qcd_static_free(qcd_static *s);
const char *qcd_static_root(const qcd_static *s);

enum MHD_Result qcd_static_serve(const qcd_static *s, qcd_request *rq);

/* Non-zero when every segment of the (percent-decoded) URL path is an
 * ordinary name: no ".", "..", hidden files, empty segments, backslashes or
 * control bytes. The lexical guard of qcd_static_serve (a fuzz target). */
int qcd_static_path_safe(const char *url);

/* Content type of a file name by its extension. */
const char *qcd_mime_type(const char *path);

#endif
