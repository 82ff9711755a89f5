/* The instance's log: a message of a category to the environment's
 * logger when that category is on (FMI 2.0.4 2.1.5, FMI 3.0 2.3.5).  The
 * bottom of the core: every other unit logs, this one calls none of them. */
#include "core_internal.h"

#include <stdarg.h>
#include <stdio.h>

#define LOG_NAME(id, name, description) name,
const char *const INST_LOG_CATEGORY_NAMES[INST_N_LOG_CATEGORIES] = {INST_LOG_CATEGORIES(LOG_NAME)};

/* A message of a category to the environment's logger, when the category is on. */
static void log_va(Instance *c, InstStatus status, int category, const char *fmt, va_list ap)
{
    if (!c || !c->logger) return;
    if (!c->log_enabled[category] && !c->log_enabled[LOG_ALL]) return;
    char text[1536];
    vsnprintf(text, sizeof text, fmt, ap);
    c->logger(c->env, c->name, status, INST_LOG_CATEGORY_NAMES[category], text);
}

void core_log_message(Instance *c, InstStatus status, int category, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    log_va(c, status, category, fmt, ap);
    va_end(ap);
}

void inst_log_error(Instance *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    log_va(c, INST_ERROR, LOG_ERROR, fmt, ap);
    va_end(ap);
}

