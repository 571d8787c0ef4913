/*
 * contracts.h - the published contracts built into qcard (embed_contracts.cmake):
 * the OpenAPI document and the job and result JSON Schemas, as they are in
 * schema/ at build time.
 */
#ifndef QCD_CONTRACTS_H
#define QCD_CONTRACTS_H

#include <stddef.h>

typedef struct qcd_contract {
    const char *name; /* "openapi.yaml", "job.schema.json", "result.schema.json" */
    const char *text; /* NUL-terminated */
    size_t len;
} qcd_contract;

/* Terminated by an entry with name NULL. */
extern const qcd_contract qcd_contracts[];

#endif
