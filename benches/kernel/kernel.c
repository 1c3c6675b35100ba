/* The plain ant-step kernel of issue 33: the reference the 2D colony's cold plan is measured
 * against. One ant at a time, one roulette per step over the (at most three) successors the turn
 * limit allows, each weighed by its static weight x pheromone, a visit stamp per cell for the
 * tabu rule and one PCG-32 draw per step; no set-up is timed.
 *
 * The map is paper-four-threats' (32 x 32 cells, 16 headings, turn limit 30 deg: three
 * successors per heading, five first moves for the start heading range [0, 90] deg, the four
 * radars forbidden) and the run is the paper budget's: 50 ants x 200 iterations, MAX-MIN
 * pheromone per move (the iteration's best route deposits, evaporation rho = 0.1, the trail
 * bounded), so that walks and steps compare with the colony's (it prints its mean steps per ant).
 * The static weights are eta^5 lambda^5 with eta the progress heuristic over the straight-line
 * distance (the colony's uses the obstacle-aware field) and lambda = 1 / (1 + T / 0.1).
 *
 * Written plainly, as a careful C programmer would: the weight is tested before the stamp (a
 * move off the map weighs 0), the wheel is a scan with an early exit.
 *
 * Usage: kernel [plans [rounds]]. Prints the best round's steps per second of the walks alone
 * (the pheromone update excluded) and of the whole loop, as one line of JSON. */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define COLS 32
#define ROWS 32
#define CELLS (COLS * ROWS)
#define DIRS 16
#define ANTS 50
#define ITERATIONS 200
#define MAX_MOVES 256 /* the colony's: min(4 (cols + rows), cells - 1) */
#define RHO 0.1
#define P_BEST 0.05

static const int DX[DIRS] = {1, 2, 1, 1, 0, -1, -1, -2, -1, -2, -1, -1, 0, 1, 1, 2};
static const int DY[DIRS] = {0, 1, 1, 2, 1, 2, 1, 1, 0, -1, -1, -2, -1, -2, -1, -1};

static const int RADAR_X[4] = {-4, 7, -3, -12};
static const int RADAR_Y[4] = {0, 6, -10, -8};
static const double RADAR_R = 3.0;

static float weight[CELLS * DIRS]; /* static weight of (cell, dir), 0 if not allowed */
static float tau[CELLS * DIRS];    /* pheromone of (cell, dir) (alpha = 1) */
static uint32_t stamp[CELLS];      /* the ant that last visited the cell */
static int offset[DIRS];
static uint8_t turns[DIRS][3];
static double dir_len[DIRS];
static uint8_t start_dirs[DIRS];
static int n_start;
static int start_cell, target_cell;

/* PCG-32 (XSH RR), O'Neill's pcg32_random_r */
typedef struct {
    uint64_t state, inc;
} pcg32;

static inline uint32_t pcg32_next(pcg32 *rng) {
    uint64_t old = rng->state;
    rng->state = old * 6364136223846793005ULL + rng->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
}

static void pcg32_seed(pcg32 *rng, uint64_t seed, uint64_t seq) {
    rng->state = 0;
    rng->inc = (seq << 1u) | 1u;
    pcg32_next(rng);
    rng->state += seed;
    pcg32_next(rng);
}

/* uniform in [0, 1) */
static inline float uniform(pcg32 *rng) { return (float)(pcg32_next(rng) >> 8) * 0x1p-24f; }

static double heading(int k) { return atan2(DY[k], DX[k]) * 180.0 / M_PI; }

static double turn(double a, double b) {
    double d = fabs(a - b);
    return d > 180.0 ? 360.0 - d : d;
}

static double dist(double x0, double y0, double x1, double y1) { return hypot(x1 - x0, y1 - y0); }

/* the map, not timed */
static void set_up(void) {
    for (int k = 0; k < DIRS; k++) {
        offset[k] = DY[k] * COLS + DX[k];
        dir_len[k] = hypot(DX[k], DY[k]);
        int n = 0;
        for (int j = 0; j < DIRS; j++)
            if (turn(heading(k), heading(j)) <= 30.0 + 1e-9) turns[k][n++] = (uint8_t)j;
        if (n != 3) {
            fprintf(stderr, "heading %d has %d successors\n", k, n);
            exit(1);
        }
        double h = heading(k);
        if (h >= -1e-9 && h <= 90.0 + 1e-9) start_dirs[n_start++] = (uint8_t)k;
    }
    /* cell (x, y) in cell coordinates, origin (-16, -16) */
    start_cell = (-14 + 16) * COLS + (-11 + 16);
    target_cell = (15 + 16) * COLS + (11 + 16);
    double tx = 11, ty = 15;
    for (int c = 0; c < CELLS; c++) {
        double x = c % COLS - 16, y = c / COLS - 16;
        for (int k = 0; k < DIRS; k++) {
            double nx = x + DX[k], ny = y + DY[k];
            weight[c * DIRS + k] = 0.0f;
            if (nx < -16 || nx >= COLS - 16 || ny < -16 || ny >= ROWS - 16) continue;
            int forbidden = 0;
            double threat = 0.0;
            for (int r = 0; r < 4; r++) {
                /* the landing and the move's midpoint outside every radar area */
                double d = dist(nx, ny, RADAR_X[r], RADAR_Y[r]);
                double m = dist((x + nx) / 2, (y + ny) / 2, RADAR_X[r], RADAR_Y[r]);
                if (d < RADAR_R || m < RADAR_R) forbidden = 1;
                threat += 0.1 * pow(RADAR_R / d, 4.0);
            }
            if (forbidden) continue;
            if (threat > 1.0) threat = 1.0;
            double lambda = 1.0 / (1.0 + threat / 0.1);
            double gi = dist(x, y, tx, ty), gj = dist(nx, ny, tx, ty);
            double eta = (1.0 + (gi - gj) / dir_len[k]) / 2.0;
            if (eta < 0.0) eta = 0.0;
            if (eta > 1.0) eta = 1.0;
            double w = pow(eta, 5.0) * pow(lambda, 5.0);
            weight[c * DIRS + k] = w > 1.17549435e-38 ? (float)w : 1.17549435e-38f;
        }
    }
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

/* One walk of ant `ant` (its stamp), its moves (cell * DIRS + dir) into `moves`; returns the
 * number of steps and sets *length (in cells) when it reaches the target, else -1. */
#ifdef WALK_NOINLINE /* for counting the walk's instructions apart (callgrind) */
__attribute__((noinline))
#endif
static int walk(pcg32 *rng, uint32_t ant, int *moves, int *steps, double *length) {
    int cell = start_cell, dir;
    stamp[cell] = ant;
    /* the first move: a roulette over the start directions */
    {
        float p[DIRS], sum = 0.0f;
        for (int j = 0; j < n_start; j++) {
            int k = start_dirs[j];
            float w = weight[cell * DIRS + k];
            if (w > 0.0f && stamp[cell + offset[k]] != ant) w *= tau[cell * DIRS + k];
            else w = 0.0f;
            p[j] = w;
            sum += w;
        }
        if (!(sum > 0.0f)) {
            *steps = 0;
            return -1;
        }
        float r = uniform(rng) * sum;
        float acc = 0.0f;
        int pick = 0;
        for (int j = 0; j < n_start; j++) {
            if (p[j] > 0.0f) {
                pick = j;
                acc += p[j];
                if (r < acc) break;
            }
        }
        dir = start_dirs[pick];
    }
    double len = 0.0;
    int n = 0;
    for (;;) {
        moves[n++] = cell * DIRS + dir;
        len += dir_len[dir];
        cell += offset[dir];
        stamp[cell] = ant;
        if (cell == target_cell) {
            *steps = n;
            *length = len;
            return 1;
        }
        if (n == MAX_MOVES) break;
        const uint8_t *t = turns[dir];
        const float *w = &weight[cell * DIRS];
        const float *ph = &tau[cell * DIRS];
        float p[3], sum = 0.0f;
        for (int j = 0; j < 3; j++) {
            int k = t[j];
            p[j] = w[k] > 0.0f && stamp[cell + offset[k]] != ant ? w[k] * ph[k] : 0.0f;
            sum += p[j];
        }
        if (!(sum > 0.0f)) break; /* a dead end */
        /* the first move whose running sum passes r; the last open one if rounding ran past */
        float r = uniform(rng) * sum, acc = 0.0f;
        int pick = 0;
        for (int j = 0; j < 3; j++) {
            if (p[j] > 0.0f) {
                pick = j;
                acc += p[j];
                if (r < acc) break;
            }
        }
        dir = t[pick];
    }
    *steps = n;
    return -1;
}

int main(int argc, char **argv) {
    int plans = argc > 1 ? atoi(argv[1]) : 20;
    int rounds = argc > 2 ? atoi(argv[2]) : 5;
    set_up();
    static int moves[2][MAX_MOVES + 1];
    double best_walk = INFINITY, best_all = INFINITY;
    long long steps_per_round = 0, ants_per_round = 0;
    double check = 0.0;
    uint32_t ant_id = 0;
    for (int round = 0; round < rounds; round++) {
        double walking = 0.0, started = now();
        long long steps_total = 0, ants = 0;
        for (int plan = 0; plan < plans; plan++) {
            for (int i = 0; i < CELLS * DIRS; i++) tau[i] = 1.0f;
            memset(stamp, 0xff, sizeof stamp);
            double best_len = INFINITY;
            int have_best = 0;
            for (int it = 0; it < ITERATIONS; it++) {
                int *mine = moves[0], *kept = moves[1];
                int kept_n = 0;
                double kept_len = INFINITY;
                double t0 = now();
                for (int a = 0; a < ANTS; a++) {
                    pcg32 rng;
                    pcg32_seed(&rng, (uint64_t)plan * 1000003u + it, (uint64_t)a);
                    int steps;
                    double len;
                    ant_id++;
                    int arrived = walk(&rng, ant_id, mine, &steps, &len);
                    steps_total += steps;
                    ants++;
                    if (arrived > 0 && len < kept_len) {
                        int *swap = kept;
                        kept = mine;
                        mine = swap;
                        kept_n = steps;
                        kept_len = len;
                    }
                }
                walking += now() - t0;
                /* MAX-MIN: evaporate, the iteration's best deposits, bounded */
                if (kept_n == 0) continue;
                if (kept_len < best_len) best_len = kept_len;
                double hi = 1.0 / (RHO * best_len);
                double p_dec = pow(P_BEST, 1.0 / kept_n);
                double lo = hi * (1.0 - p_dec) / ((3.0 - 1.0) * p_dec);
                if (!have_best) {
                    for (int i = 0; i < CELLS * DIRS; i++) tau[i] = (float)hi;
                    have_best = 1;
                }
                for (int i = 0; i < CELLS * DIRS; i++) {
                    float t = tau[i] * (float)(1.0 - RHO);
                    tau[i] = t < (float)lo ? (float)lo : t;
                }
                for (int i = 0; i < kept_n; i++) {
                    float t = tau[kept[i]] + (float)(1.0 / kept_len);
                    tau[kept[i]] = t > (float)hi ? (float)hi : t;
                }
            }
            check += best_len;
        }
        double all = now() - started;
        if (walking < best_walk) best_walk = walking;
        if (all < best_all) best_all = all;
        steps_per_round = steps_total;
        ants_per_round = ants;
    }
    printf("{\"kernel_msteps_s\": %.2f, \"whole_loop_msteps_s\": %.2f, \"steps_per_plan\": %.0f, "
           "\"steps_per_ant\": %.2f, \"plans\": %d, \"rounds\": %d, \"check\": %.3f}\n",
           steps_per_round / best_walk / 1e6, steps_per_round / best_all / 1e6,
           (double)steps_per_round / plans, (double)steps_per_round / ants_per_round, plans,
           rounds, check / rounds / plans);
    return 0;
}
