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

/* Open path without blocking (a FIFO or a device would block open or read:
 * both HTTP threads once hung on `mkfifo web/x.txt`), then keep it only when
 * it is a regular file. -1 when it is missing or anything else; *is_dir set
 * when it is a folder. */
static int open_regular(const char *path, struct stat *st, int *is_dir)
{
    *is_dir = 0;
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    if (fd < 0)
        return -1;
    if (fstat(fd, st) != 0 || !S_ISREG(st->st_mode)) {
        *is_dir = S_ISDIR(st->st_mode);
        close(fd);
        return -1;
    }
    /* Regular files never block; clear the flag for the sendfile path. */
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0)
        (void)fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    return fd;
}

/* Non-zero when Accept-Encoding takes gzip (a "gzip" coding without q=0). */
static int accepts_gzip(const char *ae)
{
    for (const char *p = ae; p && *p; p++) {
        if (strncasecmp(p, "gzip", 4) != 0)
            continue;
        const char *q = p + 4;
        while (*q == ' ')
            q++;
        if (*q == ';') {
            const char *v = strstr(q, "q=");
            if (v && strtod(v + 2, NULL) <= 0)
                continue;
        }
        return 1;
    }
    return 0;
}

/* A weak validator from size and modification time, the same for a file and
 * its .gz twin (the twin gets a suffix). */
static void make_etag(const struct stat *st, int gz, char out[64])
{
    snprintf(out, 64, "W/\"%llx-%llx%s\"", (unsigned long long)st->st_size,
             (unsigned long long)st->st_mtim.tv_sec * 1000000000ull +
                 (unsigned long long)st->st_mtim.tv_nsec,
             gz ? "-gz" : "");
}

static int etag_listed(const char *inm, const char *tag)
{
    if (!inm)
        return 0;
    if (strcmp(inm, "*") == 0)
        return 1;
    /* Compare without the weak prefix: If-None-Match uses weak comparison. */
    const char *t = strncmp(tag, "W/", 2) == 0 ? tag + 2 : tag;
    size_t n = strlen(t);
    for (const char *p = inm; (p = strstr(p, t)) != NULL; p += n)
        if (p[n] == '\0' || p[n] == ',' || p[n] == ' ')
            return 1;
    return 0;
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
    struct stat stt;
    int is_dir;
    int fd = open_regular(path, &stt, &is_dir);
    if (fd < 0 && is_dir && !dir_url) { /* a folder without the slash: its index.html */
        snprintf(path, sizeof path, "%s%s/index.html", s->real, rq->url);
        fd = open_regular(path, &stt, &is_dir);
    }
    if (fd < 0)
        return not_found(rq);
    char *real = realpath(path, NULL);
    if (!real || !inside(real, s->real)) {
        free(real);
        close(fd);
        return not_found(rq);
    }
    free(real);
    /* A pre-compressed twin (path.gz, made by scripts/build.sh for the large
     * assets) when the client takes gzip and the twin is not older. */
    int gz = 0;
    if (accepts_gzip(qcd_http_header(rq, "Accept-Encoding"))) {
        char gzpath[PATH_MAX + 4];
        snprintf(gzpath, sizeof gzpath, "%s.gz", path);
        struct stat gst;
        int gis_dir, gfd = open_regular(gzpath, &gst, &gis_dir);
        if (gfd >= 0) {
            char *greal = realpath(gzpath, NULL);
            if (greal && inside(greal, s->real) && gst.st_mtime >= stt.st_mtime) {
                close(fd);
                fd = gfd;
                stt = gst;
                gz = 1;
            } else {
                close(gfd);
            }
            free(greal);
        }
    }
    char etag[64];
    make_etag(&stt, gz, etag);
    /* no-cache: the browser revalidates every time and gets 304 while the
     * file is unchanged (the page's files are not versioned by name). */
    const char *hdr[] = {"Cache-Control",
                         "no-cache",
                         "ETag",
                         etag,
                         "Vary",
                         "Accept-Encoding",
                         gz ? "Content-Encoding" : NULL,
                         "gzip",
                         NULL};
    if (etag_listed(qcd_http_header(rq, "If-None-Match"), etag)) {
        close(fd);
        return qcd_http_send(rq, 304, NULL, NULL, 0, hdr);
    }
    return qcd_http_send_fd(rq, 200, qcd_mime_type(path), fd, (size_t)stt.st_size, hdr);
}
