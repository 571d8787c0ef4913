/*
 * api.h - the HTTP/JSON API v1 (ARCHITECTURE.md, schema/openapi.yaml): routes,
 * validation errors as RFC 9457 problems, the job resource, results and
 * their slices, evaluate, health, metrics, contracts and static files.
 *
 * qcd_api_handle is the qcd_http handler. It runs on MHD's threads and does
 * no computation except POST /api/v1/evaluate, whose budget is capped
 * (QC_EVAL_LIMITS_HTTP, evalreq.h) so that it answers in well under a second, one at a time.
 * Each MHD thread uses its own store connection (opened on first use, busy
 * timeout QCD_STORE_BUSY_MS_REQUEST, 2 s; a busy database answers 503 with
 * Retry-After).
 */
#ifndef QCD_API_H
#define QCD_API_H

#include "http.h"
#include "route.h"
#include <stdint.h>
#include "pool.h"
#include "worker.h"

#define QCD_BODY_CAP (1024 * 1024) /* request body, bytes */
/* A job's stored form: the request as stored plus its normalised spec
 * (every default written out, numbers re-serialised), bytes. A 1 MiB body
 * can come to about 2.3 MiB stored (a 200,000-point profile); past this it
 * is refused with 413 job-too-large. */
#define QCD_JOB_STORED_MAX    (2 * 1024 * 1024)
#define QCD_MAX_QUEUE_DEFAULT 1000 /* --max-queue when not given */
#define QCD_LIST_DEFAULT      50
#define QCD_LIST_MAX          500

typedef struct qcd_api_config {
    const char *db_path;
    const char *token;      /* NULL or "": writes need no authentication */
    const char *token_read; /* NULL or "": reads need no authentication */
    long max_queue;         /* 0 = unlimited */
    const char *web_dir;
    const char *schema_dir;
    qc_pool *pool;
    qcd_workers *workers;
    int workers_n, threads_n;
} qcd_api_config;

typedef struct qcd_api qcd_api;

/* Copies the configuration and reads the contracts (openapi.yaml,
 * job.schema.json) from schema_dir; a missing file is logged and its route
 * answers 404. NULL + err on failure. */
qcd_api *qcd_api_create(const qcd_api_config *cfg, char *err, size_t errlen);
void qcd_api_free(qcd_api *api);

/* From now on writes answer 503 (the daemon is shutting down). */
void qcd_api_set_draining(qcd_api *api);

enum MHD_Result qcd_api_handle(void *api, qcd_request *rq);

/* The handler of the --health-listen listener: GET/HEAD /api/v1/health and
 * /metrics only (the same answers as on the main listener, no token needed
 * for either); anything else 404. Its own connection slots keep health
 * probes answerable while clients hold every slot of the main one. */
enum MHD_Result qcd_api_handle_health(void *api, qcd_request *rq);

/* The route template a path belongs to, as the transport's opaque route tag
 * (qcd_http_config.classify). */
int qcd_api_route(const char *url);

/* Count an answered request in the metrics (qcd_http_config.observe). */
void qcd_api_observe(const qcd_request *rq, unsigned status, double seconds);

/* Routing without the HTTP layer (the handler's first step, and a fuzz
 * target): which route a method and percent-decoded path (no query) name.
 * route is QCD_ROUTE_STATIC for a static file (which checks its own method)
 * and QCD_ROUTE_OTHER for a path that names nothing (404). For the others,
 * allow lists the methods the route takes and method_ok says whether this
 * one is among them; write marks a state-changing request (--token) and
 * read_protected a read that --token-read guards. id is the {id} segment
 * (at most 32 bytes copied; longer ones give QCD_ROUTE_OTHER) and id_ok
 * whether it has the shape of a job id. Never reads past the strings. */
typedef struct qcd_match {
    qcd_route route;
    char id[33];
    int id_ok;
    const char *allow; /* static text, NULL for STATIC and OTHER */
    int method_ok;
    int write;
    int read_protected;
} qcd_match;
void qcd_api_match(const char *method, const char *url, qcd_match *out);

/* GET /api/v1/jobs query parameters, validated. */
typedef struct qcd_list_query {
    int status; /* -1 = any */
    long limit; /* 1..QCD_LIST_MAX */
    int has_cursor;
    int64_t after_created;
    char after_id[33];
} qcd_list_query;

/* Parse the values of ?status=, ?limit=, ?cursor= (each NULL when absent);
 * unknown is the first other parameter name (NULL if none). Returns 0, or
 * -1 after appending one {path, message} per problem to errors (borrowed
 * array). *q holds the defaults for fields that were absent or invalid. */
int qcd_api_list_query(const char *status, const char *limit, const char *cursor,
                       const char *unknown, qcd_list_query *q, json_t *errors);

#endif
