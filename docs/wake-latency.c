/* How much a sleeping thread's wake-up costs on this machine, against
 * spinning: two threads hand a token back and forth 20000 times, each
 * doing 5 us of work per turn, waiting either by spinning (mode 0) or on a
 * futex (mode 1). On the 2-vCPU VM of docs/performance.md: 5.4 us per
 * round trip spinning, 57-77 us with the futex, i.e. ~25-35 us per
 * wake-up, the cost that crates/jam-core/src/spin.rs avoids.
 *
 *     gcc -O2 -o /tmp/wake-latency docs/wake-latency.c -lpthread
 *     /tmp/wake-latency 0; /tmp/wake-latency 1
 */
#include <linux/futex.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

static atomic_int flag = 0;
static int mode;

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void wait_for(int v) {
    int seen;
    while ((seen = atomic_load(&flag)) != v)
        if (mode == 1)
            syscall(SYS_futex, &flag, FUTEX_WAIT, seen, NULL, NULL, 0);
}

static void set(int v) {
    atomic_store(&flag, v);
    if (mode == 1)
        syscall(SYS_futex, &flag, FUTEX_WAKE, 1, NULL, NULL, 0);
}

static void work(double us) {
    double t = now();
    while (now() - t < us * 1e-6)
        ;
}

static void *other(void *arg) {
    (void)arg;
    for (int i = 0; i < 20000; i++) {
        wait_for(2 * i + 1);
        work(5);
        set(2 * i + 2);
    }
    return NULL;
}

int main(int argc, char **argv) {
    mode = argc > 1 ? atoi(argv[1]) : 0;
    pthread_t t;
    pthread_create(&t, NULL, other, NULL);
    double t0 = now();
    for (int i = 0; i < 20000; i++) {
        set(2 * i + 1);
        work(5);
        wait_for(2 * i + 2);
    }
    double t1 = now();
    printf("%s: %.2f us per round trip\n", mode ? "futex" : "spin", (t1 - t0) / 20000 * 1e6);
    pthread_join(t, NULL);
    return 0;
}
