/* A JSON Schema (draft 2020-12) validator for the subset docs/summary.schema.json uses: type,
 * required, properties, additionalProperties, items, minItems, enum, const, minimum, $ref (to
 * "#/$defs/NAME"), allOf, if / then. A keyword outside that subset is an error, so the schema can
 * never say more than is checked. Annotations ($schema, $id, title, description, $comment, $defs)
 * are skipped. Written for the stored-answers test (answers.c), not a general validator. */
#include "schema.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const annotations[] = {"$schema", "$id", "title", "description", "$comment", "$defs", NULL};
static const char *const keywords[] = {"type",  "required", "properties", "additionalProperties", "items", "minItems", "enum",
                                       "const", "minimum",  "$ref",       "allOf",                "if",    "then",     NULL};

static int listed(const char *const *list, const char *s)
{
    for (; *list != NULL; ++list)
        if (strcmp(*list, s) == 0) return 1;
    return 0;
}

static int is_type(const cJSON *x, const char *type)
{
    if (strcmp(type, "object") == 0) return cJSON_IsObject(x);
    if (strcmp(type, "array") == 0) return cJSON_IsArray(x);
    if (strcmp(type, "string") == 0) return cJSON_IsString(x);
    if (strcmp(type, "number") == 0) return cJSON_IsNumber(x);
    if (strcmp(type, "integer") == 0) return cJSON_IsNumber(x) && x->valuedouble == floor(x->valuedouble);
    if (strcmp(type, "boolean") == 0) return cJSON_IsBool(x);
    if (strcmp(type, "null") == 0) return cJSON_IsNull(x);
    return 0;
}

static int equal(const cJSON *a, const cJSON *b) { return cJSON_Compare(a, b, 1); }

typedef struct {
    const cJSON *root; /* the schema document, for $ref */
    int report;        /* print each failure (0 inside an if) */
    const char *what;  /* the document's name, for the messages */
} ctx;

static int fail(const ctx *c, const char *path, const char *fmt, const char *arg)
{
    if (c->report) {
        printf("FAIL %s: schema: %s: ", c->what, path[0] ? path : "/");
        printf(fmt, arg);
        putchar('\n');
    }
    return 1;
}

static int check(const ctx *c, const cJSON *schema, const cJSON *x, const char *path);

static int check_type(const ctx *c, const cJSON *t, const cJSON *x, const char *path)
{
    if (cJSON_IsString(t)) return is_type(x, t->valuestring) ? 0 : fail(c, path, "not of type %s", t->valuestring);
    for (const cJSON *e = t->child; e != NULL; e = e->next)
        if (cJSON_IsString(e) && is_type(x, e->valuestring)) return 0;
    return fail(c, path, "not of any of its types%s", "");
}

static int check_object(const ctx *c, const cJSON *schema, const cJSON *x, const char *path)
{
    int bad = 0;
    const cJSON *req = cJSON_GetObjectItemCaseSensitive(schema, "required");
    for (const cJSON *r = req != NULL ? req->child : NULL; r != NULL; r = r->next)
        if (cJSON_IsObject(x) && !cJSON_HasObjectItem(x, r->valuestring)) bad += fail(c, path, "required '%s' is missing", r->valuestring);
    const cJSON *props = cJSON_GetObjectItemCaseSensitive(schema, "properties");
    const cJSON *extra = cJSON_GetObjectItemCaseSensitive(schema, "additionalProperties");
    if (!cJSON_IsObject(x) || (props == NULL && extra == NULL)) return bad;
    for (const cJSON *m = x->child; m != NULL; m = m->next) {
        char sub[1024];
        snprintf(sub, sizeof sub, "%s/%s", path, m->string);
        const cJSON *ps = props != NULL ? cJSON_GetObjectItemCaseSensitive(props, m->string) : NULL;
        if (ps != NULL) bad += check(c, ps, m, sub);
        else if (cJSON_IsFalse(extra)) bad += fail(c, sub, "not allowed here (%s)", "additionalProperties: false");
        else if (cJSON_IsObject(extra)) bad += check(c, extra, m, sub);
    }
    return bad;
}

static int check_array(const ctx *c, const cJSON *schema, const cJSON *x, const char *path)
{
    if (!cJSON_IsArray(x)) return 0;
    int bad = 0;
    const cJSON *min = cJSON_GetObjectItemCaseSensitive(schema, "minItems");
    if (min != NULL && cJSON_GetArraySize(x) < min->valuedouble) bad += fail(c, path, "fewer items than minItems%s", "");
    const cJSON *items = cJSON_GetObjectItemCaseSensitive(schema, "items");
    int i = 0;
    for (const cJSON *e = items != NULL ? x->child : NULL; e != NULL; e = e->next, ++i) {
        char sub[1024];
        snprintf(sub, sizeof sub, "%s/%d", path, i);
        bad += check(c, items, e, sub);
    }
    return bad;
}

static int check(const ctx *c, const cJSON *schema, const cJSON *x, const char *path)
{
    if (cJSON_IsTrue(schema)) return 0;
    if (!cJSON_IsObject(schema)) return fail(c, path, "the schema here is not an object%s", "");
    int bad = 0;
    for (const cJSON *k = schema->child; k != NULL; k = k->next)
        if (!listed(annotations, k->string) && !listed(keywords, k->string))
            return fail(c, path, "schema keyword '%s' is not supported by this validator", k->string);
    const cJSON *v;
    if ((v = cJSON_GetObjectItemCaseSensitive(schema, "$ref")) != NULL) {
        const char *ref = cJSON_IsString(v) ? v->valuestring : "";
        const cJSON *defs = cJSON_GetObjectItemCaseSensitive(c->root, "$defs");
        const cJSON *target = strncmp(ref, "#/$defs/", 8) == 0 ? cJSON_GetObjectItemCaseSensitive(defs, ref + 8) : NULL;
        if (target == NULL) return fail(c, path, "$ref '%s' not found (only #/$defs/NAME)", ref);
        bad += check(c, target, x, path);
    }
    if ((v = cJSON_GetObjectItemCaseSensitive(schema, "type")) != NULL && check_type(c, v, x, path)) return bad + 1;
    if ((v = cJSON_GetObjectItemCaseSensitive(schema, "const")) != NULL && !equal(v, x))
        bad += fail(c, path, "not the constant %s", cJSON_IsString(v) ? v->valuestring : "given");
    if ((v = cJSON_GetObjectItemCaseSensitive(schema, "enum")) != NULL) {
        int found = 0;
        for (const cJSON *e = v->child; e != NULL && !found; e = e->next) found = equal(e, x);
        if (!found) bad += fail(c, path, "not one of the enum's values (%s)", cJSON_IsString(x) ? x->valuestring : "");
    }
    if ((v = cJSON_GetObjectItemCaseSensitive(schema, "minimum")) != NULL && cJSON_IsNumber(x) && x->valuedouble < v->valuedouble)
        bad += fail(c, path, "below its minimum%s", "");
    bad += check_object(c, schema, x, path);
    bad += check_array(c, schema, x, path);
    if ((v = cJSON_GetObjectItemCaseSensitive(schema, "allOf")) != NULL)
        for (const cJSON *e = v->child; e != NULL; e = e->next) bad += check(c, e, x, path);
    if ((v = cJSON_GetObjectItemCaseSensitive(schema, "if")) != NULL) {
        ctx quiet = *c;
        quiet.report = 0;
        const cJSON *then = cJSON_GetObjectItemCaseSensitive(schema, "then");
        if (check(&quiet, v, x, path) == 0 && then != NULL) bad += check(c, then, x, path);
    }
    return bad;
}

int hasel_schema_validate(const cJSON *schema, const cJSON *doc, const char *what, int report)
{
    const ctx c = {schema, report, what};
    return check(&c, schema, doc, "");
}
