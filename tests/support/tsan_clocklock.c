/* ThreadSanitizer shim for `scripts/sanitize.sh tsan` (preloaded into every test process; not part of
 * any ralc binary).
 *
 * libstdc++ (GCC 12) implements std::timed_mutex::try_lock_until on the steady clock, which Fast DDS 2.9
 * uses for most of its mutexes, with pthread_mutex_clocklock. GCC 12's libtsan intercepts
 * pthread_mutex_timedlock but not pthread_mutex_clocklock, so TSan saw none of those locks, only their
 * unlocks: "unlock of an unlocked mutex" reports, and false races on everything those mutexes order.
 * This definition, found before glibc's, turns a clocklock into a timedlock (intercepted), with the
 * deadline moved to CLOCK_REALTIME. A wall-clock step during the wait shifts that deadline; acceptable in
 * a sanitizer run. */
#define _GNU_SOURCE
#include <errno.h>
#include <pthread.h>
#include <time.h>

int pthread_mutex_clocklock(pthread_mutex_t* mutex, clockid_t clock, const struct timespec* abstime) {
  if (clock == CLOCK_REALTIME) return pthread_mutex_timedlock(mutex, abstime);
  if (clock != CLOCK_MONOTONIC) return EINVAL;
  struct timespec now_clock, now_real, deadline;
  clock_gettime(CLOCK_MONOTONIC, &now_clock);
  clock_gettime(CLOCK_REALTIME, &now_real);
  long long left_ns = (long long)(abstime->tv_sec - now_clock.tv_sec) * 1000000000LL +
                      (abstime->tv_nsec - now_clock.tv_nsec);
  if (left_ns < 0) left_ns = 0;
  long long real_ns = (long long)now_real.tv_nsec + left_ns % 1000000000LL;
  deadline.tv_sec = now_real.tv_sec + (time_t)(left_ns / 1000000000LL) + (time_t)(real_ns / 1000000000LL);
  deadline.tv_nsec = (long)(real_ns % 1000000000LL);
  return pthread_mutex_timedlock(mutex, &deadline);
}
