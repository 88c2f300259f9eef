/* The daemon's event log: one line per event on stderr, with a UTC
 * timestamp and the job id the event belongs to; and the clocks events and
 * job records are stamped with. */
#ifndef MSCD_LOG_H
#define MSCD_LOG_H

/* job: the job id, or NULL for events of no job ("-" in the line). The
 * formatted text has control characters replaced by '?', so a hostile mesh
 * or job name cannot forge log lines. Thread-safe. */
void mscd_log(const char *job, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Wall-clock Unix time in seconds (job timestamps). */
double mscd_now(void);
/* Monotonic seconds (durations, throttling, deadlines). */
double mscd_mono(void);

#endif
