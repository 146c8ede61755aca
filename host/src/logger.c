/* The FMI 2.0 logger callback is variadic (printf-style). Stable Rust cannot define a variadic
 * function, so this shim formats the message with vsnprintf and hands the finished text to a
 * plain Rust callback stored in the component environment. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*sfmu_log_sink)(void *sink_data, const char *instance_name, int status,
                              const char *category, const char *message);

/* What the host passes as fmi2CallbackFunctions.componentEnvironment. */
typedef struct {
    sfmu_log_sink sink;
    void *sink_data;
} sfmu_host_environment;

void sfmu_host_logger(void *environment, const char *instance_name, int status,
                      const char *category, const char *format, ...) {
    sfmu_host_environment *env = (sfmu_host_environment *)environment;
    if (env == NULL || env->sink == NULL) {
        return;
    }
    char small[1024];
    va_list args;
    va_start(args, format);
    int needed = vsnprintf(small, sizeof small, format ? format : "", args);
    va_end(args);
    if (needed < 0) {
        env->sink(env->sink_data, instance_name, status, category, "(unformattable log message)");
        return;
    }
    if ((size_t)needed < sizeof small) {
        env->sink(env->sink_data, instance_name, status, category, small);
        return;
    }
    char *large = (char *)malloc((size_t)needed + 1);
    if (large == NULL) {
        env->sink(env->sink_data, instance_name, status, category, small);
        return;
    }
    va_start(args, format);
    vsnprintf(large, (size_t)needed + 1, format ? format : "", args);
    va_end(args);
    env->sink(env->sink_data, instance_name, status, category, large);
    free(large);
}
