/*
 * api.h - the HTTP/JSON API v1 (ARCHITECTURE.md, schema/openapi.yaml): routes,
 * validation errors as RFC 9457 problems, the job resource, results and
 * their slices, evaluate, health, metrics, contracts and static files.
 *
 * qcd_api_handle is the qcd_http handler. It runs on MHD's threads and does
 * no computation except POST /api/v1/evaluate, whose budget is capped
 * (QCD_EVAL_*) so that it answers in well under a second, one at a time.
 * Each MHD thread uses its own SQLite connection (opened on first use, busy
 * timeout 2 s; a busy database answers 503 with Retry-After).
 */
#ifndef QCD_API_H
#define QCD_API_H

#include "http.h"
#include "pool.h"
#include "worker.h"

#define QCD_BODY_CAP      (1024 * 1024) /* request body, bytes */
#define QCD_LIST_DEFAULT  50
#define QCD_LIST_MAX      500
#define QCD_EVAL_MAX_MC   2000  /* Monte Carlo samples of one evaluate */
#define QCD_EVAL_MAX_WORK 1.2e7 /* (1 + 15 Taylor + mc) simulations x time steps */
#define QCD_EVAL_MAX_ROAD 2.0e7 /* spectral lines x time steps of the road */

typedef struct qcd_api_config {
    const char *db_path;
    const char *token; /* NULL or "": no authentication */
    long max_queue;    /* 0 = unlimited */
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

/* The route template a path belongs to (for metrics). */
qcd_route qcd_api_route(const char *url);

#endif
