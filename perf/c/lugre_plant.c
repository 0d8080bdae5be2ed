/*
 * The LuGre mover (paper eq 1-6) stepped by hand-written C, for the comparison harness only
 * (never shipped in an FMU). Built by `lugre-perf bench-compare` with `cc -O2 -shared -fPIC`.
 *
 * Two integrators behind one doStep-like call:
 *
 * - lp_step_rodas4: the project's own scheme (ode/src/rosenbrock.rs, rodas4.rs and
 *   fmu-plant/src/model.rs Plant::step), written again: RODAS4 with the same coefficients, error
 *   norm, initial-step estimate, Gustafsson step control, landing rule and carried step size,
 *   the displacement integrated within the step, the split at load-step times and the same
 *   tolerances. It takes the same substeps as the FMU, to rounding.
 * - lp_step_first_order: a simple first-order scheme with n equal substeps: the bristle state
 *   by its exact exponential update for frozen v, then a semi-implicit update of v (viscous
 *   term implicit) and x (with the new v).
 *
 * The state is an opaque heap object made once by lp_new; no call allocates after that.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Parameters, in the order of the array given to lp_new. */
enum {
    P_SIGMA0, P_SIGMA1, P_SIGMA2, P_FC, P_FS, P_VS, P_M0,
    P_LOAD1_TIME, P_LOAD1_MASS, P_LOAD2_TIME, P_LOAD2_MASS,
    P_X0, P_V0, P_Z0, P_RTOL, P_MAX_SUBSTEPS,
    P_COUNT
};

/* Tolerance scales, as fmu-plant/src/model.rs. */
#define X_SCALE 1e-2
#define V_SCALE 1e-2
#define Z_SCALE_FACTOR 10.0

typedef struct {
    double sigma0, sigma1, sigma2, fc, fs, vs, m0;
    double load_time[2], load_mass[2];
    double x0, v0, z0;
    double rtol, atol[3];
    unsigned max_substeps;
    double y[3];
    double h_next; /* carried step size; 0 = none yet */
} lp_plant;

/* The ODE of one stretch: mass, theta and u held. */
typedef struct {
    const lp_plant *p;
    double mass, theta, u;
} sys_t;

/* RODAS4, transformed coefficients (Hairer & Wanner, RODAS METH = 1). */
#define STAGES 6
/* exp(-a), or 0 beyond a = 100 (e^-100 < 2^-144), as the Rust plant does (ode/src/math.rs
 * exp_neg): no subnormal arithmetic, no underflow path (errno). */
static double exp_neg(double a) { return a > 100.0 ? 0.0 : exp(-a); }

static const double GAMMA = 0.25;
static const double A[STAGES][STAGES - 1] = {
    {0, 0, 0, 0, 0},
    {0.1544e1, 0, 0, 0, 0},
    {0.9466785280815826, 0.2557011698983284, 0, 0, 0},
    {0.3314825187068521e1, 0.2896124015972201e1, 0.9986419139977817, 0, 0},
    {0.1221224509226641e1, 0.6019134481288629e1, 0.1253708332932087e2, -0.687886036105895, 0},
    {0.1221224509226641e1, 0.6019134481288629e1, 0.1253708332932087e2, -0.687886036105895, 1.0},
};
static const double CC[STAGES][STAGES - 1] = {
    {0, 0, 0, 0, 0},
    {-0.56688e1, 0, 0, 0, 0},
    {-0.2430093356833875e1, -0.2063599157091915, 0, 0, 0},
    {-0.1073529058151375, -0.9594562251023355e1, -0.2047028614809616e2, 0, 0},
    {0.7496443313967647e1, -0.1024680431464352e2, -0.3399990352819905e2, 0.117089089320616e2, 0},
    {0.8083246795921522e1, -0.7981132988064893e1, -0.3152159432874371e2, 0.1631930543123136e2,
     -0.6058818238834054e1},
};

static const double SAFETY = 0.9, FAC_MIN = 0.2, FAC_MAX = 6.0;
/* x^(1/4) as two correctly rounded square roots, as ode/src/math.rs quarter_root. */
static double quarter_root(double x) { return sqrt(sqrt(x)); }
static const double FAC_FAILURE = 0.25;
static const unsigned MAX_FAILURES = 8;

enum { OK = 0, ERR_TOO_MANY_STEPS = 1, ERR_STEP_TOO_SMALL = 2, ERR_NON_FINITE = 3,
       ERR_SINGULAR = 4, ERR_ARGUMENT = 5 };

static double sgn(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

static double g_of(const lp_plant *p, double v) {
    double r = v * (1.0 / p->vs);
    return p->fc + (p->fs - p->fc) * exp_neg(r * r);
}

static double bristle_rate(const lp_plant *p, double theta, double v) {
    return theta * p->sigma0 / g_of(p, v) * fabs(v);
}

static void rhs(const sys_t *s, const double y[3], double f[3]) {
    const lp_plant *p = s->p;
    double v = y[1], z = y[2];
    double z_dot = v - bristle_rate(p, s->theta, v) * z;
    double friction = p->sigma0 * z + p->sigma1 * z_dot + p->sigma2 * v;
    f[0] = v;
    f[1] = (s->u - friction) * (1.0 / s->mass);
    f[2] = z_dot;
}

static void jacobian(const sys_t *s, const double y[3], double j[3][3]) {
    const lp_plant *p = s->p;
    double v = y[1], z = y[2], th = s->theta;
    /* g, g' and the bristle rate from one exponential, as the Rust plant (z_dot_partials). */
    double r = v * (1.0 / p->vs);
    double e = exp_neg(r * r);
    double g = p->fc + (p->fs - p->fc) * e;
    double dg = -2.0 * r / p->vs * (p->fs - p->fc) * e;
    double drate = th * p->sigma0 * (sgn(v) * g - fabs(v) * dg) / (g * g);
    double dzd_dv = 1.0 - drate * z;
    double dzd_dz = -(th * p->sigma0 / g * fabs(v));
    double df_dv = p->sigma1 * dzd_dv + p->sigma2;
    double df_dz = p->sigma0 + p->sigma1 * dzd_dz;
    double m = s->mass;
    j[0][0] = 0.0; j[0][1] = 1.0;          j[0][2] = 0.0;
    j[1][0] = 0.0; j[1][1] = -df_dv / m;   j[1][2] = -df_dz / m;
    j[2][0] = 0.0; j[2][1] = dzd_dv;       j[2][2] = dzd_dz;
}

static int finite3(const double v[3]) {
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* LU with partial pivoting, as ode/src/linalg.rs. Returns 0 if singular or not finite. */
/* inv_diag holds 1 / U_ii: the solve multiplies where it would divide, as the Rust Lu. */
typedef struct { double a[3][3]; double inv_diag[3]; int perm[3]; } lu_t;

static int lu_factor(lu_t *lu) {
    double scale = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            if (!isfinite(lu->a[i][j])) return 0;
            if (fabs(lu->a[i][j]) > scale) scale = fabs(lu->a[i][j]);
        }
    if (scale == 0.0) return 0;
    double tiny = 3.0 * 2.220446049250313e-16 * scale;
    for (int k = 0; k < 3; k++) lu->perm[k] = k;
    for (int k = 0; k < 3; k++) {
        int p = k;
        for (int i = k + 1; i < 3; i++)
            if (fabs(lu->a[i][k]) > fabs(lu->a[p][k])) p = i;
        if (fabs(lu->a[p][k]) <= tiny) return 0;
        if (p != k) {
            for (int j = 0; j < 3; j++) {
                double t = lu->a[p][j]; lu->a[p][j] = lu->a[k][j]; lu->a[k][j] = t;
            }
            int t = lu->perm[p]; lu->perm[p] = lu->perm[k]; lu->perm[k] = t;
        }
        double pivot = lu->a[k][k];
        for (int i = k + 1; i < 3; i++) {
            double l = lu->a[i][k] / pivot;
            lu->a[i][k] = l;
            for (int j = k + 1; j < 3; j++) lu->a[i][j] -= l * lu->a[k][j];
        }
    }
    for (int k = 0; k < 3; k++) lu->inv_diag[k] = 1.0 / lu->a[k][k];
    return 1;
}

static void lu_solve(const lu_t *lu, const double b[3], double x[3]) {
    for (int i = 0; i < 3; i++) {
        double s = b[lu->perm[i]];
        for (int j = 0; j < i; j++) s -= lu->a[i][j] * x[j];
        x[i] = s;
    }
    for (int i = 2; i >= 0; i--) {
        double s = x[i];
        for (int j = i + 1; j < 3; j++) s -= lu->a[i][j] * x[j];
        x[i] = s * lu->inv_diag[i];
    }
}

/* RMS of err_i / (atol_i + rtol max(|y0_i|, |y1_i|)). */
static double error_norm(const double y0[3], const double y1[3], const double err[3],
                         double rtol, const double atol[3]) {
    double sum = 0.0;
    for (int i = 0; i < 3; i++) {
        double m = fabs(y0[i]) > fabs(y1[i]) ? fabs(y0[i]) : fabs(y1[i]);
        double sc = atol[i] + rtol * m;
        if (sc < 2.2250738585072014e-308) sc = 2.2250738585072014e-308;
        double q = err[i] / sc;
        sum += q * q;
    }
    return sqrt(sum / 3.0);
}

/* One attempt of size h: 0 ok (y_new, err set), 1 non-finite, 2 singular. */
static int attempt(const sys_t *s, const double y[3], const double f0[3], const double jac[3][3],
                   double h, const lp_plant *p, double y_new[3], double *err) {
    lu_t lu;
    double c = 1.0 / (h * GAMMA);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) lu.a[i][j] = (i == j ? c : 0.0) - jac[i][j];
    if (!lu_factor(&lu)) return 2;
    double u[STAGES][3];
    double arg[3] = {y[0], y[1], y[2]};
    for (int i = 0; i < STAGES; i++) {
        double r[3];
        if (i == 0) {
            r[0] = f0[0]; r[1] = f0[1]; r[2] = f0[2];
        } else {
            arg[0] = y[0]; arg[1] = y[1]; arg[2] = y[2];
            for (int j = 0; j < i; j++)
                for (int k = 0; k < 3; k++) arg[k] += u[j][k] * A[i][j];
            rhs(s, arg, r);
        }
        for (int j = 0; j < i; j++) {
            double cj = CC[i][j] / h;
            for (int k = 0; k < 3; k++) r[k] += u[j][k] * cj;
        }
        /* d_i h df/dt is zero: the inputs are held, f does not depend on t. */
        lu_solve(&lu, r, u[i]);
        if (!finite3(u[i])) return 1;
    }
    for (int k = 0; k < 3; k++) y_new[k] = arg[k] + u[STAGES - 1][k];
    *err = error_norm(y, y_new, u[STAGES - 1], p->rtol, p->atol);
    if (!isfinite(*err) || !finite3(y_new)) return 1;
    return 0;
}

static double rms_scaled(const double v[3], const double y[3], const lp_plant *p) {
    /* error_norm with tolerance atol_i + rtol |y_i| and rtol 0, of v against zero. */
    double sum = 0.0;
    for (int i = 0; i < 3; i++) {
        double sc = p->atol[i] + p->rtol * fabs(y[i]);
        if (sc < 2.2250738585072014e-308) sc = 2.2250738585072014e-308;
        double q = v[i] / sc;
        sum += q * q;
    }
    return sqrt(sum / 3.0);
}

static double initial_step(const sys_t *s, const double y[3], const double f0[3], double span,
                           const lp_plant *p, unsigned *rhs_evals) {
    double d0 = rms_scaled(y, y, p);
    double d1 = rms_scaled(f0, y, p);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (h0 > span) h0 = span;
    double y1[3], f1[3], df[3];
    for (int k = 0; k < 3; k++) y1[k] = y[k] + f0[k] * h0;
    rhs(s, y1, f1);
    (*rhs_evals)++;
    for (int k = 0; k < 3; k++) df[k] = f1[k] - f0[k];
    double d2 = rms_scaled(df, y, p) / h0;
    if (!isfinite(d2)) return h0;
    double dmax = d1 > d2 ? d1 : d2;
    double h1;
    if (dmax <= 1e-15) {
        h1 = h0 * 1e-3 > 1e-6 ? h0 * 1e-3 : 1e-6;
    } else {
        h1 = quarter_root(0.01 / dmax);
    }
    double h = 100.0 * h0;
    if (h1 < h) h = h1;
    if (span < h) h = span;
    return h;
}

/* Integrates y from t0 to t1 > t0; *steps gets accepted + rejected. y unchanged on error. */
static int integrate(lp_plant *p, const sys_t *s, double t0, double t1, double y[3],
                     unsigned max_steps, unsigned *steps) {
    unsigned accepted = 0, rejected = 0, rhs_evals = 0;
    *steps = 0;
    if (!finite3(y)) return ERR_NON_FINITE;
    if (t1 == t0) return OK;
    double span = t1 - t0;
    double t = t0;
    double yc[3] = {y[0], y[1], y[2]};
    double f0[3], jac[3][3];
    rhs(s, yc, f0);
    if (!finite3(f0)) return ERR_NON_FINITE;
    double h = p->h_next > 0.0 ? p->h_next : initial_step(s, yc, f0, span, p, &rhs_evals);
    if (h > span) h = span;
    int need_jac = 1, need_rhs = 0, last_rejected = 0;
    unsigned failures = 0;
    int have_prev = 0;
    double prev_h = 0.0, prev_err = 0.0;
    for (;;) {
        if (accepted + rejected >= max_steps) { *steps = accepted + rejected; return ERR_TOO_MANY_STEPS; }
        if (need_rhs) {
            rhs(s, yc, f0);
            if (!finite3(f0)) return ERR_NON_FINITE;
            need_rhs = 0;
        }
        if (need_jac) {
            jacobian(s, yc, jac);
            for (int i = 0; i < 3; i++)
                if (!finite3(jac[i])) return ERR_NON_FINITE;
            need_jac = 0;
        }
        double remaining = t1 - t;
        double h_step;
        int last;
        if (h * 1.01 >= remaining) { h_step = remaining; last = 1; }
        else if (2.0 * h > remaining) { h_step = 0.5 * remaining; last = 0; }
        else { h_step = h; last = 0; }
        if (t + h_step == t) return ERR_STEP_TOO_SMALL;
        double y_new[3], err;
        int a = attempt(s, yc, f0, jac, h_step, p, y_new, &err);
        if (a == 0) {
            failures = 0;
            if (err <= 1.0) {
                accepted++;
                t = last ? t1 : t + h_step;
                yc[0] = y_new[0]; yc[1] = y_new[1]; yc[2] = y_new[2];
                double fac = SAFETY / quarter_root(err);
                if (h_step == h) {
                    if (have_prev) {
                        double fac_gus = SAFETY * (h_step / prev_h) *
                                         quarter_root(prev_err / (err * err));
                        if (fac_gus < fac) fac = fac_gus;
                    }
                    have_prev = 1;
                    prev_h = h_step;
                    prev_err = err > 1e-2 ? err : 1e-2;
                }
                if (fac < FAC_MIN) fac = FAC_MIN;
                if (fac > FAC_MAX) fac = FAC_MAX;
                if (last_rejected && fac > 1.0) fac = 1.0;
                double h_new = h_step * fac;
                last_rejected = 0;
                if (last) {
                    double carry = (h_step < h && h_new >= h_step) ? (h_new > h ? h_new : h) : h_new;
                    p->h_next = carry;
                    y[0] = yc[0]; y[1] = yc[1]; y[2] = yc[2];
                    *steps = accepted + rejected;
                    return OK;
                }
                h = h_new;
                need_rhs = 1;
                need_jac = 1;
            } else {
                rejected++;
                last_rejected = 1;
                double fac = SAFETY / quarter_root(err);
                if (fac < FAC_MIN) fac = FAC_MIN;
                h = h_step * fac;
            }
        } else {
            rejected++;
            failures++;
            last_rejected = 1;
            h = h_step * FAC_FAILURE;
            if (failures >= MAX_FAILURES) return a == 1 ? ERR_NON_FINITE : ERR_SINGULAR;
        }
    }
}

static double added_mass(const lp_plant *p, double t) {
    double m = 0.0;
    for (int i = 0; i < 2; i++)
        if (p->load_mass[i] != 0.0 && t >= p->load_time[i]) m += p->load_mass[i];
    return p->m0 + m;
}

/* Earliest active load-step time strictly inside (t, t_end), or t_end. */
static double next_event(const lp_plant *p, double t, double t_end) {
    double best = t_end;
    for (int i = 0; i < 2; i++) {
        double ti = p->load_time[i];
        if (p->load_mass[i] != 0.0 && ti > t && ti < t_end && ti < best) best = ti;
    }
    return best;
}

lp_plant *lp_new(const double *params, unsigned n) {
    if (n != P_COUNT) return NULL;
    lp_plant *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->sigma0 = params[P_SIGMA0]; p->sigma1 = params[P_SIGMA1]; p->sigma2 = params[P_SIGMA2];
    p->fc = params[P_FC]; p->fs = params[P_FS]; p->vs = params[P_VS]; p->m0 = params[P_M0];
    p->load_time[0] = params[P_LOAD1_TIME]; p->load_mass[0] = params[P_LOAD1_MASS];
    p->load_time[1] = params[P_LOAD2_TIME]; p->load_mass[1] = params[P_LOAD2_MASS];
    p->x0 = params[P_X0]; p->v0 = params[P_V0]; p->z0 = params[P_Z0];
    p->rtol = params[P_RTOL];
    p->max_substeps = (unsigned)params[P_MAX_SUBSTEPS];
    p->atol[0] = p->rtol * X_SCALE;
    p->atol[1] = p->rtol * V_SCALE;
    p->atol[2] = p->rtol * (Z_SCALE_FACTOR * p->fs / p->sigma0);
    p->y[0] = p->x0; p->y[1] = p->v0; p->y[2] = p->z0;
    p->h_next = 0.0;
    return p;
}

void lp_free(lp_plant *p) { free(p); }

void lp_reset(lp_plant *p) {
    p->y[0] = p->x0; p->y[1] = p->v0; p->y[2] = p->z0;
    p->h_next = 0.0;
}

void lp_state(const lp_plant *p, double out[3]) {
    out[0] = p->y[0]; out[1] = p->y[1]; out[2] = p->y[2];
}

/* RODAS4 over [t, t + h] with u held; *substeps gets the integrator steps. State unchanged on
 * error (non-zero return). */
int lp_step_rodas4(lp_plant *p, double t, double h, double u, unsigned *substeps) {
    *substeps = 0;
    if (!(isfinite(t) && isfinite(h) && isfinite(u)) || h < 0.0) return ERR_ARGUMENT;
    if (h == 0.0) return OK;
    double t_end = t + h;
    double y_saved[3] = {p->y[0], p->y[1], p->y[2]};
    double h_saved = p->h_next;
    double x_start = p->y[0];
    p->y[0] = 0.0;
    unsigned budget = p->max_substeps;
    double s = t;
    for (;;) {
        double e = next_event(p, s, t_end);
        double mass = added_mass(p, s);
        sys_t sys = {p, mass, p->m0 / mass, u};
        unsigned steps;
        int rc = integrate(p, &sys, s, e, p->y, budget, &steps);
        if (rc != OK) {
            memcpy(p->y, y_saved, sizeof y_saved);
            p->h_next = h_saved;
            return rc;
        }
        budget = budget > steps ? budget - steps : 0;
        *substeps += steps;
        if (e == t_end) {
            p->y[0] += x_start;
            return OK;
        }
        s = e;
    }
}

/* One substep of size dt of the first-order scheme: exact exponential update of z for frozen v,
 * then semi-implicit v and x. */
static void first_order_substep(lp_plant *p, double theta, double mass, double u, double dt) {
    double x = p->y[0], v = p->y[1], z = p->y[2];
    double r = bristle_rate(p, theta, v);
    double z_new;
    if (r * dt > 1e-12) {
        double z_ss = v / r;
        z_new = z_ss + (z - z_ss) * exp(-r * dt);
    } else {
        z_new = z + v * dt; /* the r -> 0 limit */
    }
    /* Friction with the step's mean dz/dt; the viscous term taken at the new v. */
    double f_bristle = p->sigma0 * z_new + p->sigma1 * (z_new - z) / dt;
    double v_new = (v + dt * (u - f_bristle) / mass) / (1.0 + dt * p->sigma2 / mass);
    p->y[0] = x + dt * v_new;
    p->y[1] = v_new;
    p->y[2] = z_new;
}

/* The first-order scheme with n equal substeps per step (split at load-step times, each piece
 * getting its share of n, at least one). */
int lp_step_first_order(lp_plant *p, double t, double h, double u, unsigned n) {
    if (!(isfinite(t) && isfinite(h) && isfinite(u)) || h < 0.0 || n == 0) return ERR_ARGUMENT;
    if (h == 0.0) return OK;
    double t_end = t + h;
    double s = t;
    for (;;) {
        double e = next_event(p, s, t_end);
        double mass = added_mass(p, s);
        double theta = p->m0 / mass;
        unsigned k = (unsigned)ceil((double)n * (e - s) / h - 1e-9);
        if (k == 0) k = 1;
        double dt = (e - s) / k;
        for (unsigned i = 0; i < k; i++) first_order_substep(p, theta, mass, u, dt);
        if (e == t_end) return finite3(p->y) ? OK : ERR_NON_FINITE;
        s = e;
    }
}
