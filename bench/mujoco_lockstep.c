// MuJoCo's own lockstep ceiling on this machine: two Gymnasium Pusher-v5 models (the
// anchor's XML, 5 physics steps and mj_rnePostConstraint per env step, as
// Gymnasium's MujocoEnv does), stepped three ways in interleaved blocks, in the pattern
// `reachlab bench` steps its VecEnv of 2 (less its rollout variant):
//   one thread   both envs in turn on the caller's thread,
//   lockstep     env 0 on the caller's thread, env 1 on a spinning worker, both meeting
//                after every env step (a vector env's `step`),
//   free         each env on its own thread, never waiting for the other.
// A round is K env steps of each env (K = 1: a vector env's step; larger K: rounds as
// long as a heavier env's step). Prints the medians over blocks of lockstep ÷ one
// thread, free ÷ one thread and lockstep ÷ free as JSON. Built and run by
// bench/compare.sh against the anchor venv's libmujoco; usage:
//   mujoco_lockstep PUSHER.xml [blocks 20] [rounds per block 1000] [K 1]
#define _POSIX_C_SOURCE 200809L
#include <mujoco/mujoco.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define FRAME_SKIP 5
#define EPISODE_STEPS 100

typedef struct {
  mjModel *m;
  mjData *d;
  uint64_t rng;
  int t;
} Env;

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// One env step: uniform controls in the actuators' ranges, 5 physics steps, and a
// reset at the end of Pusher-v5's 100-step episode.
static void env_step(Env *e) {
  for (int i = 0; i < e->m->nu; i++) {
    e->rng = e->rng * 6364136223846793005ULL + 1442695040888963407ULL;
    double u = (double)(e->rng >> 11) / 9007199254740992.0;
    double lo = e->m->actuator_ctrlrange[2 * i], hi = e->m->actuator_ctrlrange[2 * i + 1];
    e->d->ctrl[i] = lo + u * (hi - lo);
  }
  mj_step(e->m, e->d);
  for (int k = 1; k < FRAME_SKIP; k++) mj_step(e->m, e->d);
  mj_rnePostConstraint(e->m, e->d);
  if (++e->t == EPISODE_STEPS) {
    mj_resetData(e->m, e->d);
    e->t = 0;
  }
}

// Env steps per round (K).
static int steps_per_round = 1;

static void round_step(Env *e) {
  for (int k = 0; k < steps_per_round; k++) env_step(e);
}

static Env env_new(mjModel *m, uint64_t seed) {
  Env e = {m, mj_makeData(m), seed * 0x9E3779B97F4A7C15ULL + 1, 0};
  return e;
}

// The lockstep worker of one block: says it is running, then steps env 1 once for each
// new round after the one it starts at, until told to stop (so it does not spin through
// the other variants). The block's clock starts once it runs, so neither the thread's
// start nor its vCPU's wake-up is timed (reachlab's pool workers live for the whole
// bench; waking one costs under 0.1 % of a block there).
static atomic_long round_no, done_no;
static atomic_int stop, running;
static Env *worker_env;

static void *lockstep_worker(void *arg) {
  long seen = *(long *)arg;
  atomic_store_explicit(&running, 1, memory_order_release);
  for (;;) {
    long r;
    while ((r = atomic_load_explicit(&round_no, memory_order_acquire)) == seen)
      if (atomic_load_explicit(&stop, memory_order_acquire)) return NULL;
    seen = r;
    round_step(worker_env);
    atomic_store_explicit(&done_no, seen, memory_order_release);
  }
}

typedef struct {
  Env *env;
  int rounds;
  double secs;
} FreeRun;

static void *free_run(void *arg) {
  FreeRun *f = arg;
  double t0 = now();
  for (int i = 0; i < f->rounds; i++) round_step(f->env);
  f->secs = now() - t0;
  return NULL;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, n, sizeof *v, cmp);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s PUSHER.xml [blocks 20] [rounds per block 1000] [env steps per round 1]\n", argv[0]);
    return 2;
  }
  char err[1000];
  mjModel *m = mj_loadXML(argv[1], NULL, err, sizeof err);
  if (!m) {
    fprintf(stderr, "cannot load %s: %s\n", argv[1], err);
    return 2;
  }
  int blocks = argc > 2 ? atoi(argv[2]) : 20, rounds = argc > 3 ? atoi(argv[3]) : 1000;
  steps_per_round = argc > 4 ? atoi(argv[4]) : 1;
  if (blocks < 1 || rounds < 2 || steps_per_round < 1) {
    fprintf(stderr, "blocks and env steps per round must be >= 1, rounds per block >= 2\n");
    return 2;
  }
  Env one[2] = {env_new(m, 0), env_new(m, 1)};
  Env lock[2] = {env_new(m, 0), env_new(m, 1)};
  Env free_env[2] = {env_new(m, 0), env_new(m, 1)};
  worker_env = &lock[1];

  double *lock_speedup = malloc(blocks * sizeof(double)), *free_speedup = malloc(blocks * sizeof(double)),
         *efficiency = malloc(blocks * sizeof(double));
  long r = 0;
  for (int b = 0; b < blocks; b++) {
    double t0 = now();
    for (int i = 0; i < rounds / 2; i++) round_step(&one[0]), round_step(&one[1]);
    double one_secs = now() - t0;

    long start = r;
    pthread_t worker;
    atomic_store(&stop, 0);
    atomic_store(&running, 0);
    pthread_create(&worker, NULL, lockstep_worker, &start);
    while (!atomic_load_explicit(&running, memory_order_acquire)) {
    }
    t0 = now();
    for (int i = 0; i < rounds; i++) {
      atomic_store_explicit(&round_no, ++r, memory_order_release);
      round_step(&lock[0]);
      while (atomic_load_explicit(&done_no, memory_order_acquire) != r) {
      }
    }
    double lock_rate = 2.0 * rounds / (now() - t0);
    atomic_store(&stop, 1);
    pthread_join(worker, NULL);

    FreeRun helper = {&free_env[1], rounds, 0}, mine = {&free_env[0], rounds, 0};
    pthread_t h;
    pthread_create(&h, NULL, free_run, &helper);
    free_run(&mine);
    pthread_join(h, NULL);
    double free_rate = rounds / mine.secs + rounds / helper.secs;

    t0 = now();
    for (int i = rounds / 2; i < rounds; i++) round_step(&one[0]), round_step(&one[1]);
    double one_rate = 2.0 * rounds / (one_secs + now() - t0);

    lock_speedup[b] = lock_rate / one_rate;
    free_speedup[b] = free_rate / one_rate;
    efficiency[b] = lock_rate / free_rate;
  }
  printf("{\"envs\": 2, \"blocks\": %d, \"rounds\": %d, \"env_steps_per_round\": %d, \"lockstep_speedup\": %.4f, \"free_threads_speedup\": %.4f, "
         "\"lockstep_efficiency\": %.4f}\n",
         blocks, rounds, steps_per_round, median(lock_speedup, blocks), median(free_speedup, blocks), median(efficiency, blocks));
  return 0;
}
