/* Status texts and the error record helpers declared in status.h. */
#include "status.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int hasel_error_set(hasel_error *err, int status, const char *fmt, ...)
{
    if (err == NULL || err->status != HASEL_OK) return status;
    err->status = status;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
    return status;
}

void hasel_error_prefix(hasel_error *err, const char *fmt, ...)
{
    if (err == NULL) return;
    char prefix[HASEL_ERROR_MESSAGE_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    /* Truncation is acceptable here: the start of the message, which names the file, survives. */
    char joined[2 * HASEL_ERROR_MESSAGE_MAX + 2];
    snprintf(joined, sizeof joined, "%s: %s", prefix, err->message);
    memcpy(err->message, joined, sizeof err->message - 1);
    err->message[sizeof err->message - 1] = '\0';
}

void hasel_error_clear(hasel_error *err)
{
    if (err == NULL) return;
    err->status = HASEL_OK;
    err->message[0] = '\0';
}

const char *hasel_status_text(int status)
{
    switch (status) {
#define HASEL_STATUS_CASE(name, value, text) \
    case name: return text;
        HASEL_STATUS_LIST(HASEL_STATUS_CASE)
#undef HASEL_STATUS_CASE
    }
    return "unknown status";
}

int hasel_status_is_input_error(int status)
{
    return status > HASEL_OK && status < 100;
}
