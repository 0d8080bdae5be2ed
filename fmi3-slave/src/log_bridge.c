/* The models log through fmi2-slave's `Log`, which calls an FMI 2.0 logger: a C-variadic
 * function (environment, instanceName, status, category, format, ...) that `Log` always calls
 * with the format "%s" and one string. An FMI 3.0 master gives a fmi3LogMessageCallback
 * (environment, status, category, message) instead. This function is the FMI 2.0 logger that
 * `Log` is given; its environment is a bridge that holds the master's FMI 3.0 callback and
 * environment. Status values 0-4 (OK, Warning, Discard, Error, Fatal) are the same in both
 * standards. The instance name is dropped: an FMI 3.0 master knows its instance by the
 * environment it passed. */

#include <stdarg.h>
#include <stddef.h>

typedef void (*lugre_fmi3_log_message)(void *environment, unsigned int status,
                                       const char *category, const char *message);

/* Laid out as `Bridge` in src/logger.rs (repr(C)). */
typedef struct {
    lugre_fmi3_log_message callback;
    void *environment;
} lugre_fmi3_bridge;

void lugre_fmi3_log_bridge(void *bridge, const char *instance_name, int status,
                           const char *category, const char *format, ...) {
    (void)instance_name;
    (void)format; /* always "%s" (fmi2-slave's Log) */
    va_list args;
    va_start(args, format);
    const char *message = va_arg(args, const char *);
    va_end(args);
    const lugre_fmi3_bridge *b = (const lugre_fmi3_bridge *)bridge;
    if (b != NULL && b->callback != NULL) {
        b->callback(b->environment, (unsigned int)status, category, message);
    }
}
