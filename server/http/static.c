/*
 * static.c - safe static file hosting for the web/ folder (see static.h).
 *
 * Two independent guards: a lexical check of every path segment before any
 * file system call, then realpath() of the opened target compared with the
 * folder's own realpath, so a symlink cannot lead outside either.
 */
#define _DEFAULT_SOURCE /* realpath with a NULL buffer */
#include "static.h"
#include "log.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

struct qcd_static {
    char *root; /* as given */
    char *real; /* realpath at open, NULL if the folder is missing */
};

qcd_static *qcd_static_open(const char *root)
{
    qcd_static *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    s->root = strdup(root);
    s->real = realpath(root, NULL);
    if (!s->root) {
        qcd_static_free(s);
        return NULL;
    }
    if (!s->real)
        qcd_log(QCD_LOG_WARN, "--web %s: %s (static files will answer 404)", root, strerror(errno));
    return s;
}

void qcd_static_free(qcd_static *s)
{
    if (!s)
        return;
    free(s->root);
    free(s->real);
    free(s);
}

const char *qcd_static_root(const qcd_static *s)
{
    return s->real ? s->real : s->root;
}

static const struct {
    const char *ext, *type;
} mime[] = {
    {"html", "text/html; charset=utf-8"},
    {"htm", "text/html; charset=utf-8"},
    {"js", "text/javascript; charset=utf-8"},
    {"mjs", "text/javascript; charset=utf-8"},
    {"css", "text/css; charset=utf-8"},
    {"json", "application/json"},
    {"map", "application/json"},
    {"svg", "image/svg+xml"},
    {"png", "image/png"},
    {"jpg", "image/jpeg"},
    {"jpeg", "image/jpeg"},
    {"gif", "image/gif"},
    {"webp", "image/webp"},
    {"ico", "image/vnd.microsoft.icon"},
    {"txt", "text/plain; charset=utf-8"},
    {"md", "text/markdown; charset=utf-8"},
    {"csv", "text/csv; charset=utf-8"},
    {"yaml", "application/yaml"},
    {"yml", "application/yaml"},
    {"wasm", "application/wasm"},
    {"woff", "font/woff"},
    {"woff2", "font/woff2"},
    {"ttf", "font/ttf"},
    {"pdf", "application/pdf"},
};

const char *qcd_mime_type(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(slash ? slash : path, '.');
    if (dot)
        for (size_t i = 0; i < sizeof mime / sizeof mime[0]; i++)
            if (strcasecmp(dot + 1, mime[i].ext) == 0)
                return mime[i].type;
    return "application/octet-stream";
}

int qcd_static_path_safe(const char *url)
{
    if (url[0] != '/')
        return 0;
    if (strchr(url, '\\') || strstr(url, "//"))
        return 0;
    const char *p = url + 1;
    while (*p) {
        const char *e = strchr(p, '/');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n > 0 && p[0] == '.') /* ".", "..", hidden files */
            return 0;
        for (size_t i = 0; i < n; i++)
            if ((unsigned char)p[i] < 0x20 || p[i] == 0x7f)
                return 0;
        if (!e)
            break;
        p = e + 1;
    }
    return strlen(url) < PATH_MAX - 64;
}

static enum MHD_Result not_found(qcd_request *rq)
{
    return qcd_http_problem(rq, 404, "not-found", NULL, "no such file", NULL, NULL);
}

static int inside(const char *real, const char *root)
{
    size_t n = strlen(root);
    return strncmp(real, root, n) == 0 && (real[n] == '/' || real[n] == '\0');
}

enum MHD_Result qcd_static_serve(const qcd_static *s, qcd_request *rq)
{
    if (strcmp(rq->method, "GET") != 0 && strcmp(rq->method, "HEAD") != 0) {
        static const char *const allow[] = {"Allow", "GET, HEAD", NULL};
        return qcd_http_problem(rq, 405, "method-not-allowed", NULL,
                                "static files answer GET and HEAD only", NULL, allow);
    }
    if (!s->real || !qcd_static_path_safe(rq->url))
        return not_found(rq);
    char path[PATH_MAX];
    size_t ul = strlen(rq->url);
    int dir_url = rq->url[ul - 1] == '/';
    snprintf(path, sizeof path, "%s%s%s", s->real, rq->url, dir_url ? "index.html" : "");
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return not_found(rq);
    struct stat stt;
    if (fstat(fd, &stt) != 0) {
        close(fd);
        return not_found(rq);
    }
    if (S_ISDIR(stt.st_mode)) { /* a folder without the slash: its index.html */
        close(fd);
        snprintf(path, sizeof path, "%s%s/index.html", s->real, rq->url);
        fd = open(path, O_RDONLY | O_CLOEXEC);
        if (fd < 0 || fstat(fd, &stt) != 0) {
            if (fd >= 0)
                close(fd);
            return not_found(rq);
        }
    }
    char *real = realpath(path, NULL);
    if (!S_ISREG(stt.st_mode) || !real || !inside(real, s->real)) {
        free(real);
        close(fd);
        return not_found(rq);
    }
    free(real);
    static const char *const hdr[] = {"Cache-Control", "no-cache", NULL};
    return qcd_http_send_fd(rq, 200, qcd_mime_type(path), fd, (size_t)stt.st_size, hdr);
}
