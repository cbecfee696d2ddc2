/* The JSON Schema subset validator of the stored-answers test (see schema.c). */
#ifndef HASEL_TEST_SCHEMA_H
#define HASEL_TEST_SCHEMA_H

#include <cjson/cJSON.h>

/* The number of failures of doc against schema (0: valid); with report, each is printed as one
 * "FAIL what: schema: path: reason" line. */
int hasel_schema_validate(const cJSON *schema, const cJSON *doc, const char *what, int report);

#endif
