/* Compiled kernels of swarmpath: the path cost and IPSOBOA's per-iteration loops.
 *
 * Built at install by setuptools (setup.py, an optional extension: without a compiler the
 * package installs without it and uses its numpy code). It needs only the CPython API:
 * arrays come in through the buffer protocol (float64 C-contiguous, checked), outputs are
 * arrays the caller allocates. The GIL is released while a kernel runs.
 *
 * Bit for bit reproducibility: every expression is written in the operation order of the
 * numpy code it replaces (and of the numba kernels it superseded), with the same libm
 * functions (sqrt, atan2, pow); it must be compiled without fast-math and without FMA
 * contraction (setup.py passes -ffp-contract=off; the pragmas below say the same to
 * compilers that read them). MAX/MIN are Python's max(a, b) / min(a, b) for two floats
 * (the first argument wins ties and NaN comparisons), which is what the numba kernels did.
 *
 * path_terms(X, ends, cyl, radar, params, out, clearance_too, prisms, edges)
 *     X (P, 3n) decision vectors; ends (2, 3): start, goal; cyl (K, 7): centre x, y,
 *     radius, r_in, r_out, h_count, f_count (a cylinder counts for a segment whose lowest
 *     point is below h_count and whose highest is above f_count); radar (R, 5): centre x,
 *     y, z, r_min, r_max; params (10,): h_min, h_max, h_mid, w1, w2, w3, w4, radar
 *     constant T, penalty P, violation weight; prisms (Q, 10): the polygon volumes'
 *     bounding box x0, y0, x1, y1, z_lo, z_hi (the vertical extent in which one counts),
 *     r_in, r_out, first edge, edge count; edges (E, 4): x0, y0, x1, y1 of every ring edge
 *     (swarmpath.airspace.segments.PrismSet.packed); out (8, P) float64: total, length,
 *     threat, altitude, smoothness, violation, min_clearance, feasible (1.0 or 0.0). New
 *     terms come as more array arguments and more params entries.
 * path_terms(X, ends, cyl, radar, params, out, clearance_too, prisms, edges, ground, grid, pyramid, levels)
 *     The same over terrain (docs/model.md §7): ground (10,): x0, y0, dx, dy, sampling
 *     step, needed height above the ground (D + ground clearance), 1.0 when z is above
 *     the ground (0.0: ENU z), rows, cols, levels; grid (rows, cols) the heights; pyramid
 *     the max pyramid of swarmpath.terrain.Terrain.pyramid and levels (L, 3) its table.
 *     out is (9, P): row 8 is the lowest height above the ground along the path (computed
 *     only with clearance_too; else +inf). The segments' ground samples are skipped where
 *     the pyramid proves they cannot change the largest shortfall, which gives the same
 *     shortfall as visiting them all.
 * ipsoboa_move(X, V, pbest, g, f, u, Xn, w1, w2, p_switch, c1, c2, lb, ub)
 * ipsoboa_best(X, F, pbest, pcost) -> index of the best personal best
 *     See swarmpath/optimizers/ipsoboa.py (the numpy expressions they equal).
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(_MSC_VER)
#pragma fp_contract(off)
#endif

#define MAX(a, b) ((b) > (a) ? (b) : (a))
#define MIN(a, b) ((b) < (a) ? (b) : (a))

/* ------------------------------------------------------------------ buffers */

typedef struct {
    Py_buffer view;
    int held;
} Arg;

static void release_all(Arg *args, int n)
{
    for (int i = 0; i < n; i++) {
        if (args[i].held) {
            PyBuffer_Release(&args[i].view);
            args[i].held = 0;
        }
    }
}

/* A C-contiguous float64 buffer of `ndim` dimensions, writable when asked.
 * ndim < 0: any number of dimensions (the size is what counts). */
static int get_array(PyObject *obj, Arg *arg, const char *name, int ndim, int writable)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &arg->view, flags) < 0) {
        PyErr_Format(PyExc_TypeError, "%s: expected a C-contiguous%s array", name, writable ? " writable" : "");
        return -1;
    }
    arg->held = 1;
    const char *fmt = arg->view.format ? arg->view.format : "B";
    if (*fmt == '=' || *fmt == '@' || (PY_LITTLE_ENDIAN && *fmt == '<'))
        fmt++;  /* native byte order */
    if (fmt[0] != 'd' || fmt[1] != '\0' || arg->view.itemsize != 8) {
        PyErr_Format(PyExc_TypeError, "%s: expected a float64 array, got format '%s'", name,
                     arg->view.format ? arg->view.format : "B");
        return -1;
    }
    if (ndim >= 0 && arg->view.ndim != ndim) {
        PyErr_Format(PyExc_ValueError, "%s: expected %d dimensions, got %d", name, ndim, arg->view.ndim);
        return -1;
    }
    return 0;
}

static Py_ssize_t dim(const Arg *arg, int i) { return arg->view.shape[i]; }
static Py_ssize_t size(const Arg *arg) { return arg->view.len / arg->view.itemsize; }
static double *dbl(const Arg *arg) { return (double *)arg->view.buf; }

static int check_args(Py_ssize_t nargs, Py_ssize_t want, const char *fn)
{
    if (nargs != want) {
        PyErr_Format(PyExc_TypeError, "%s() takes %zd arguments (%zd given)", fn, want, nargs);
        return -1;
    }
    return 0;
}

static int get_double(PyObject *obj, double *out, const char *name)
{
    *out = PyFloat_AsDouble(obj);
    if (*out == -1.0 && PyErr_Occurred()) {
        PyErr_Format(PyExc_TypeError, "%s: expected a float", name);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------ path cost */

enum { P_HMIN, P_HMAX, P_HMID, P_W1, P_W2, P_W3, P_W4, P_RADAR, P_PENALTY, P_VWEIGHT, N_PARAMS };
enum { T_TOTAL, T_LENGTH, T_THREAT, T_ALTITUDE, T_SMOOTH, T_VIOLATION, T_CLEARANCE, T_FEASIBLE, N_TERMS };

typedef struct {
    const double *grid, *pyr, *levels;
    double x0, y0, dx, dy, step, need, inv_dx, inv_dy; /* inv_*: for the pyramid's cell ranges only */
    Py_ssize_t ny, nx, L;
    int above_ground;
} Ground;

enum { G_X0, G_Y0, G_DX, G_DY, G_STEP, G_NEED, G_ABOVE, G_ROWS, G_COLS, G_LEVELS, N_GROUND };

typedef struct {
    const double *start, *goal, *cyl, *radar, *prm;
    Py_ssize_t K, R;
    int clearance_too;
    const Ground *ground; /* NULL: flat ground at z = 0, never checked */
    const double *prisms, *edges;
    Py_ssize_t Q;
    double *tbuf; /* room for the crossings of the largest footprint */
} Scene;

enum { C_X, C_Y, C_R, C_RIN, C_ROUT, C_HCOUNT, C_FCOUNT, N_CYL };
enum { Q_X0, Q_Y0, Q_X1, Q_Y1, Q_ZLO, Q_ZHI, Q_RIN, Q_ROUT, Q_FIRST, Q_COUNT, N_PRISM };

/* Distance from the point (px, py) to the segment (x0, y0)-(x1, y1). */
static double point_segment(double px, double py, double x0, double y0, double x1, double y1)
{
    const double ex = x1 - x0, ey = y1 - y0;
    double den = ex * ex + ey * ey;
    if (!(den > 0.0))
        den = 1.0;
    double t = ((px - x0) * ex + (py - y0) * ey) / den;
    t = MIN(MAX(t, 0.0), 1.0);
    const double dx = px - x0 - t * ex, dy = py - y0 - t * ey;
    return sqrt(dx * dx + dy * dy);
}

/* The segment A-B against a footprint's n edges (swarmpath.airspace.segments, the same
 * formulas): returns the distance d (0 when the segment touches or enters the footprint)
 * and writes the share of the segment inside it to *inside. tbuf: room for n doubles. */
static double segment_polygon(double ax, double ay, double bx, double by, const double *e, Py_ssize_t n,
                              double *tbuf, double *inside)
{
    const double sx = bx - ax, sy = by - ay;
    const int degenerate = !(sx * sx + sy * sy > 0.0);
    const double lx = degenerate ? 1.0 : sx, ly = degenerate ? 0.0 : sy;
    double d = INFINITY;
    int before = 0;
    Py_ssize_t nt = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        const double x0 = e[4 * i], y0 = e[4 * i + 1], x1 = e[4 * i + 2], y1 = e[4 * i + 3];
        const double d1 = MIN(point_segment(ax, ay, x0, y0, x1, y1), point_segment(bx, by, x0, y0, x1, y1));
        const double d2 = MIN(point_segment(x0, y0, ax, ay, bx, by), point_segment(x1, y1, ax, ay, bx, by));
        d = MIN(d, MIN(d1, d2));
        const double s0 = lx * (y0 - ay) - ly * (x0 - ax);
        const double s1 = lx * (y1 - ay) - ly * (x1 - ax);
        if ((s0 > 0.0) != (s1 > 0.0)) {
            const double t = ((x0 - ax) * (y1 - y0) - (y0 - ay) * (x1 - x0)) / (s1 - s0);
            if (t < 0.0)
                before ^= 1;
            else if (t < 1.0 && !degenerate) {
                Py_ssize_t k = nt++; /* insertion sort: a few crossings at most, usually */
                while (k > 0 && tbuf[k - 1] > t) {
                    tbuf[k] = tbuf[k - 1];
                    k--;
                }
                tbuf[k] = t;
            }
        }
    }
    if (nt == 0) {
        *inside = before ? 1.0 : 0.0;
        return before ? 0.0 : d;
    }
    double share = 0.0, prev = 0.0;
    int in = before;
    for (Py_ssize_t k = 0; k < nt; k++) {
        if (in)
            share += tbuf[k] - prev;
        prev = tbuf[k];
        in ^= 1;
    }
    if (in)
        share += 1.0 - tbuf[nt - 1];
    *inside = share;
    return 0.0;
}

/* Bilinear height at (x, y), coordinates clamped to the grid: swarmpath.terrain.bilinear. */
static double ground_height(const Ground *g, double x, double y)
{
    double u = (x - g->x0) / g->dx, v = (y - g->y0) / g->dy;
    if (u < 0.0)
        u = 0.0;
    if (u > (double)g->nx - 1.0)
        u = (double)g->nx - 1.0;
    if (v < 0.0)
        v = 0.0;
    if (v > (double)g->ny - 1.0)
        v = (double)g->ny - 1.0;
    double fj = floor(u), fi = floor(v);
    if (fj > (double)g->nx - 2.0)
        fj = (double)g->nx - 2.0;
    if (fi > (double)g->ny - 2.0)
        fi = (double)g->ny - 2.0;
    const Py_ssize_t j = (Py_ssize_t)fj, i = (Py_ssize_t)fi;
    const double fu = u - fj, fv = v - fi;
    const double *r0 = g->grid + i * g->nx + j, *r1 = r0 + g->nx;
    return (1.0 - fv) * ((1.0 - fu) * r0[0] + fu * r0[1]) + fv * ((1.0 - fu) * r1[0] + fu * r1[1]);
}

static Py_ssize_t clamp_index(double f, Py_ssize_t n)
{
    if (!(f > 0.0))
        return 0;
    if (f > (double)(n - 1))
        return n - 1;
    return (Py_ssize_t)f;
}

/* The highest node of the rows i0..i1 and columns j0..j1 (at most 2 x 2 blocks of the
 * coarsest pyramid level whose blocks hold the range): a bound of the bilinear height. */
static double pyramid_max(const Ground *g, Py_ssize_t i0, Py_ssize_t i1, Py_ssize_t j0, Py_ssize_t j1)
{
    Py_ssize_t k = 0;
    while (k < g->L - 1 && ((i1 >> k) - (i0 >> k) > 1 || (j1 >> k) - (j0 >> k) > 1))
        k++;
    const double *t = g->levels + 3 * k;
    const double *lvl = g->pyr + (Py_ssize_t)t[0];
    const Py_ssize_t cols = (Py_ssize_t)t[2];
    double m = -INFINITY;
    for (Py_ssize_t I = i0 >> k; I <= (i1 >> k); I++)
        for (Py_ssize_t J = j0 >> k; J <= (j1 >> k); J++)
            m = MAX(m, lvl[I * cols + J]);
    return m;
}

/* Ground samples k = 0..n of the segment a + (k / n) s (ENU z): the largest shortfall
 * need - (z - H) (0 when every sample is clear); *lowest gets the lowest z - H when
 * `all` is set (every sample visited), else the runs of samples the pyramid proves unable
 * to beat the worst shortfall found so far (0 at first) are skipped, so the maximum is the
 * same as visiting them all (branch and bound, depth first). */
static double ground_shortfall(const Ground *g, double ax, double ay, double az, double sx, double sy,
                               double sz, Py_ssize_t n, int all, double *lowest)
{
    double worst = 0.0;
    const double dn = (double)n;
    if (all) {
        for (Py_ssize_t k = 0; k <= n; k++) {
            const double t = (double)k / dn;
            const double x = ax + t * sx, y = ay + t * sy, z = az + t * sz;
            const double above = z - ground_height(g, x, y);
            *lowest = MIN(*lowest, above);
            worst = MAX(worst, g->need - above);
        }
        return worst;
    }
    Py_ssize_t stack[2 * 64];
    int top = 0;
    stack[0] = 0;
    stack[1] = n;
    top = 1;
    while (top > 0) {
        top--;
        const Py_ssize_t k0 = stack[2 * top], k1 = stack[2 * top + 1];
        const double t0 = k0 == 0 ? 0.0 : (double)k0 / dn, t1 = k1 == n ? 1.0 : (double)k1 / dn;
        const double xa = ax + t0 * sx, ya = ay + t0 * sy, za = az + t0 * sz;
        const double xb = ax + t1 * sx, yb = ay + t1 * sy, zb = az + t1 * sz;
        /* the cells the run touches, widened by a hair: the reciprocals round */
        const Py_ssize_t j0 = clamp_index(floor((MIN(xa, xb) - g->x0) * g->inv_dx - 1e-9), g->nx);
        const Py_ssize_t j1 = clamp_index(floor((MAX(xa, xb) - g->x0) * g->inv_dx + 1e-9) + 1.0, g->nx);
        const Py_ssize_t i0 = clamp_index(floor((MIN(ya, yb) - g->y0) * g->inv_dy - 1e-9), g->ny);
        const Py_ssize_t i1 = clamp_index(floor((MAX(ya, yb) - g->y0) * g->inv_dy + 1e-9) + 1.0, g->ny);
        const double hmax = pyramid_max(g, i0, i1, j0, j1);
        /* no sample of the run can fall short by more than need - (lowest z - highest ground):
         * skip it when that does not exceed the worst shortfall found (0 at first: a clear
         * run); the margin covers the rounding of a bilinear value above its largest node */
        if (g->need - (MIN(za, zb) - hmax) + 1e-9 * (1.0 + fabs(hmax) + fabs(za) + fabs(zb)) <= worst)
            continue;
        if (k1 - k0 <= 8 || top >= 63) {
            for (Py_ssize_t k = k0; k <= k1; k++) {
                const double t = (double)k / dn;
                const double x = ax + t * sx, y = ay + t * sy, z = az + t * sz;
                worst = MAX(worst, g->need - (z - ground_height(g, x, y)));
            }
            continue;
        }
        const Py_ssize_t mid = k0 + (k1 - k0) / 2;
        stack[2 * top] = mid;
        stack[2 * top + 1] = k1;
        stack[2 * top + 2] = k0;
        stack[2 * top + 3] = mid;
        top += 2;
    }
    return worst;
}

/* Every term of one path: pts (M, 3) in ENU, start and goal included; ref (M, 3): the same
 * points with z in the scenario's altitude reference (pts itself without terrain, or with
 * z not above the ground), for the band and F3; writes out[t * stride]. */
#if defined(__GNUC__) || defined(__clang__)
#define INLINE static inline __attribute__((always_inline))
#else
#define INLINE static inline
#endif

/* `terrain` is a constant at each call site, so the flat loop compiles without the ground code. */
INLINE void path_cost(const Scene *s, const double *pts, const double *ref, Py_ssize_t M, double *out,
                      Py_ssize_t stride, const int terrain)
{
    const double *cyl = s->cyl, *radar = s->radar;
    const double h_min = s->prm[P_HMIN], h_max = s->prm[P_HMAX], h_mid = s->prm[P_HMID];
    double f1 = 0.0, t_cyl = 0.0, v_cyl = 0.0, clearance = INFINITY, radar_sum = 0.0, f4 = 0.0;
    double t_pol = 0.0, v_pol = 0.0;
    double prev_sx = 0.0, prev_sy = 0.0, prev_theta = 0.0;
    double v_ground = 0.0, lowest = INFINITY;
    const Ground *g = terrain ? s->ground : NULL;
    int collide = 0;
    for (Py_ssize_t j = 0; j < M - 1; j++) {
        const double ax = pts[3 * j], ay = pts[3 * j + 1], az = pts[3 * j + 2];
        const double bx = pts[3 * j + 3], by = pts[3 * j + 4], bz = pts[3 * j + 5];
        const double sx = bx - ax, sy = by - ay, sz = bz - az;
        f1 += sqrt(sx * sx + sy * sy + sz * sz);
        /* cylinders: horizontal point-to-segment distance */
        const double low = MIN(az, bz), high = MAX(az, bz);
        double denom = sx * sx + sy * sy;
        if (!(denom > 0.0))
            denom = 1.0;
        const double x_lo = MIN(ax, bx), x_hi = MAX(ax, bx);
        const double y_lo = MIN(ay, by), y_hi = MAX(ay, by);
        for (Py_ssize_t k = 0; k < s->K; k++) {
            const double *c = cyl + N_CYL * k;
            if (!(low < c[C_HCOUNT]) || !(high > c[C_FCOUNT]))
                continue;
            if (!s->clearance_too) {
                /* a cylinder more than r_out outside the segment's box cannot touch it */
                const double r_out = c[C_ROUT];
                if (c[C_X] < x_lo - r_out || c[C_X] > x_hi + r_out || c[C_Y] < y_lo - r_out
                    || c[C_Y] > y_hi + r_out)
                    continue;
            }
            const double px = c[C_X] - ax, py = c[C_Y] - ay;
            double t = (px * sx + py * sy) / denom;
            t = MIN(MAX(t, 0.0), 1.0);
            const double dx = px - t * sx, dy = py - t * sy;
            const double d = sqrt(dx * dx + dy * dy);
            const double r_in = c[C_RIN], r_out = c[C_ROUT];
            if (d <= r_out)
                t_cyl += r_out - MAX(d, r_in);
            if (d <= r_in) {
                collide = 1;
                v_cyl += r_in - d;
            }
            clearance = MIN(clearance, d - c[C_R]);
        }
        /* polygon volumes: horizontal segment-to-footprint distance */
        for (Py_ssize_t q = 0; q < s->Q; q++) {
            const double *g = s->prisms + N_PRISM * q;
            if (!(low < g[Q_ZHI]) || !(high > g[Q_ZLO]))
                continue;
            const double r_in = g[Q_RIN], r_out = g[Q_ROUT];
            /* a footprint whose box is more than r_out outside the segment's box cannot touch it */
            if (!s->clearance_too && (g[Q_X0] > x_hi + r_out || g[Q_X1] < x_lo - r_out || g[Q_Y0] > y_hi + r_out
                                      || g[Q_Y1] < y_lo - r_out))
                continue;
            double inside;
            const double d = segment_polygon(ax, ay, bx, by, s->edges + 4 * (Py_ssize_t)g[Q_FIRST],
                                             (Py_ssize_t)g[Q_COUNT], s->tbuf, &inside);
            if (d <= r_out)
                t_pol += r_out - MAX(d, r_in);
            if (d <= r_in) {
                collide = 1;
                v_pol += r_in - d + inside * sqrt(sx * sx + sy * sy);
            }
            clearance = MIN(clearance, d);
        }
        /* radars: 3D point-to-segment distance */
        if (s->R > 0) {
            double denom3 = sx * sx + sy * sy + sz * sz;
            if (!(denom3 > 0.0))
                denom3 = 1.0;
            for (Py_ssize_t r = 0; r < s->R; r++) {
                const double *q = radar + 5 * r;
                const double px = q[0] - ax, py = q[1] - ay, pz = q[2] - az;
                double t = (px * sx + py * sy + pz * sz) / denom3;
                t = MIN(MAX(t, 0.0), 1.0);
                const double dx = px - t * sx, dy = py - t * sy, dz = pz - t * sz;
                const double d = sqrt(dx * dx + dy * dy + dz * dz);
                if (d > q[4])
                    continue;
                if (d >= q[3])
                    radar_sum += pow(q[3] / MAX(d, 1e-300), 4.0);
                else
                    radar_sum += 1.0;
            }
        }
        /* ground clearance: samples every `step` metres of the horizontal length */
        if (g) {
            double cells = ceil(sqrt(sx * sx + sy * sy) / g->step);
            if (!(cells >= 1.0))
                cells = 1.0;
            v_ground += ground_shortfall(g, ax, ay, az, sx, sy, sz, (Py_ssize_t)cells, s->clearance_too, &lowest);
        }
        /* smoothness: turning angle with the previous segment, climb-angle change */
        const double theta = atan2(sz, sqrt(sx * sx + sy * sy));
        if (j > 0) {
            const double cross = fabs(prev_sx * sy - prev_sy * sx);
            /* + 0.0 turns a -0.0 dot into +0.0: two zero-length projections give
             * phi = atan2(0, +0) = 0, not atan2(0, -0) = pi */
            const double dot = 0.0 + prev_sx * sx + prev_sy * sy;
            f4 += atan2(cross, dot) + fabs(theta - prev_theta);
        }
        prev_sx = sx;
        prev_sy = sy;
        prev_theta = theta;
    }
    double f3 = 0.0, v_alt = 0.0;
    for (Py_ssize_t i = 0; i < M; i++) {
        const double z = ref[3 * i + 2];
        f3 += fabs(z - h_mid);
        v_alt += MAX(h_min - z, 0.0) + MAX(z - h_max, 0.0);
    }
    const double *prm = s->prm;
    double threat = t_cyl + prm[P_RADAR] * radar_sum;
    double violation = v_cyl + v_alt;
    if (s->Q > 0) { /* added last, as the numpy code does (nothing changes without polygons) */
        threat = threat + t_pol;
        violation = violation + v_pol;
    }
    int ok = !collide && !(v_alt > 0.0);
    if (g) {
        violation = violation + v_ground;
        ok = ok && !(v_ground > 0.0);
        out[N_TERMS * stride] = lowest;
    }
    double total = prm[P_W1] * f1 + prm[P_W2] * threat + prm[P_W3] * f3 + prm[P_W4] * f4;
    if (!ok)
        total = prm[P_PENALTY] + total + prm[P_VWEIGHT] * violation;
    out[T_TOTAL * stride] = total;
    out[T_LENGTH * stride] = f1;
    out[T_THREAT * stride] = threat;
    out[T_ALTITUDE * stride] = f3;
    out[T_SMOOTH * stride] = f4;
    out[T_VIOLATION * stride] = violation;
    out[T_CLEARANCE * stride] = clearance;
    out[T_FEASIBLE * stride] = ok ? 1.0 : 0.0;
}

/* Small paths (the usual: 10 waypoints) use a stack buffer for the points. */
#define STACK_POINTS 64

static PyObject *py_path_terms(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    /* args: the arrays X..OUT, clearance_too, then PRISMS, EDGES and the optional ground arrays */
    enum { X, ENDS, CYL, RADAR, PARAMS, OUT, N_ARRAYS, PRISMS = N_ARRAYS, EDGES, N_FLAT, GPRM = N_FLAT, GRID, PYR,
           LEVELS, N_ALL };
    static const char *names[N_ALL] = {"X", "ends", "cyl", "radar", "params", "out", "prisms", "edges", "ground",
                                       "grid", "pyramid", "levels"};
    Arg a[N_ALL];
    memset(a, 0, sizeof(a));
    if (nargs != N_FLAT + 1 && nargs != N_ALL + 1) {
        PyErr_Format(PyExc_TypeError, "path_terms() takes %d or %d arguments (%zd given)", N_FLAT + 1,
                     N_ALL + 1, nargs);
        return NULL;
    }
    const int terrain = nargs == N_ALL + 1;
    int clearance_too = PyObject_IsTrue(args[N_ARRAYS]);
    if (clearance_too < 0)
        return NULL;
    if (get_array(args[X], &a[X], names[X], 2, 0) < 0
        || get_array(args[ENDS], &a[ENDS], names[ENDS], -1, 0) < 0
        || get_array(args[CYL], &a[CYL], names[CYL], 2, 0) < 0
        || get_array(args[RADAR], &a[RADAR], names[RADAR], 2, 0) < 0
        || get_array(args[PARAMS], &a[PARAMS], names[PARAMS], 1, 0) < 0
        || get_array(args[OUT], &a[OUT], names[OUT], 2, 1) < 0
        || get_array(args[PRISMS + 1], &a[PRISMS], names[PRISMS], 2, 0) < 0
        || get_array(args[EDGES + 1], &a[EDGES], names[EDGES], 2, 0) < 0)
        goto fail;
    const Py_ssize_t Q = dim(&a[PRISMS], 0), E = dim(&a[EDGES], 0);
    Py_ssize_t most_edges = 0;
    if (dim(&a[PRISMS], 1) != 10 || dim(&a[EDGES], 1) != 4) {
        PyErr_SetString(PyExc_ValueError, "prisms (Q, 10) and edges (E, 4) expected");
        goto fail;
    }
    for (Py_ssize_t q = 0; q < Q; q++) {
        const double *g = dbl(&a[PRISMS]) + 10 * q;
        const double first = g[Q_FIRST], count = g[Q_COUNT];
        if (!(first >= 0.0) || !(count >= 1.0) || first != floor(first) || count != floor(count)
            || first + count > (double)E) {
            PyErr_SetString(PyExc_ValueError, "prisms: a footprint's edges lie outside edges");
            goto fail;
        }
        most_edges = MAX(most_edges, (Py_ssize_t)count);
    }
    Ground ground;
    if (terrain) {
        for (int i = GPRM; i < N_ALL; i++)
            if (get_array(args[i + 1], &a[i], names[i], i == GRID ? 2 : (i == LEVELS ? 2 : 1), 0) < 0)
                goto fail;
        const double *gp = dbl(&a[GPRM]);
        if (size(&a[GPRM]) != N_GROUND) {
            PyErr_SetString(PyExc_ValueError, "ground: (10,) expected");
            goto fail;
        }
        ground.x0 = gp[G_X0];
        ground.y0 = gp[G_Y0];
        ground.dx = gp[G_DX];
        ground.dy = gp[G_DY];
        ground.inv_dx = 1.0 / gp[G_DX];
        ground.inv_dy = 1.0 / gp[G_DY];
        ground.step = gp[G_STEP];
        ground.need = gp[G_NEED];
        ground.above_ground = gp[G_ABOVE] != 0.0;
        ground.ny = (Py_ssize_t)gp[G_ROWS];
        ground.nx = (Py_ssize_t)gp[G_COLS];
        ground.L = (Py_ssize_t)gp[G_LEVELS];
        ground.grid = dbl(&a[GRID]);
        ground.pyr = dbl(&a[PYR]);
        ground.levels = dbl(&a[LEVELS]);
        if (ground.ny < 2 || ground.nx < 2 || dim(&a[GRID], 0) != ground.ny || dim(&a[GRID], 1) != ground.nx
            || ground.L < 1 || dim(&a[LEVELS], 0) != ground.L || dim(&a[LEVELS], 1) != 3
            || !(ground.dx > 0.0) || !(ground.dy > 0.0) || !(ground.step > 0.0)) {
            PyErr_SetString(PyExc_ValueError, "ground, grid and levels do not describe one terrain grid");
            goto fail;
        }
        for (Py_ssize_t k = 0; k < ground.L; k++) {
            const double *t = ground.levels + 3 * k;
            if (t[0] < 0.0 || t[0] + t[1] * t[2] > (double)size(&a[PYR])) {
                PyErr_SetString(PyExc_ValueError, "levels: a level lies outside the pyramid");
                goto fail;
            }
        }
    }
    const Py_ssize_t P = dim(&a[X], 0), d = dim(&a[X], 1), n = d / 3, M = n + 2;
    if (d % 3 != 0) {
        PyErr_Format(PyExc_ValueError, "X: expected 3n columns, got %zd", d);
        goto fail;
    }
    if (size(&a[ENDS]) != 6 || dim(&a[CYL], 1) != N_CYL || dim(&a[RADAR], 1) != 5 || size(&a[PARAMS]) != N_PARAMS) {
        PyErr_SetString(PyExc_ValueError, "ends (2, 3), cyl (K, 7), radar (R, 5) and params (10,) expected");
        goto fail;
    }
    if (dim(&a[OUT], 0) != N_TERMS + terrain || dim(&a[OUT], 1) != P) {
        PyErr_Format(PyExc_ValueError, "out: (%d, %zd) expected", N_TERMS + terrain, P);
        goto fail;
    }
    double *tbuf = NULL;
    if (most_edges && !(tbuf = PyMem_RawMalloc(most_edges * sizeof(double)))) {
        PyErr_NoMemory();
        goto fail;
    }
    Scene s = {dbl(&a[ENDS]), dbl(&a[ENDS]) + 3, dbl(&a[CYL]), dbl(&a[RADAR]), dbl(&a[PARAMS]),
               dim(&a[CYL], 0), dim(&a[RADAR], 0), clearance_too, terrain ? &ground : NULL,
               dbl(&a[PRISMS]), dbl(&a[EDGES]), Q, tbuf};
    double stack[6 * STACK_POINTS];
    double *pts = stack;
    if (M > STACK_POINTS && !(pts = PyMem_RawMalloc(6 * M * sizeof(double)))) {
        PyMem_RawFree(tbuf);
        PyErr_NoMemory();
        goto fail;
    }
    double *apts = pts + 3 * M; /* the points in ENU z, when z is above the ground */
    const int shift = terrain && ground.above_ground;
    const double *x = dbl(&a[X]);
    double *out = dbl(&a[OUT]);
    Py_BEGIN_ALLOW_THREADS
    memcpy(pts, s.start, 3 * sizeof(double));
    memcpy(pts + 3 * (M - 1), s.goal, 3 * sizeof(double));
    for (Py_ssize_t p = 0; p < P; p++) {
        memcpy(pts + 3, x + p * d, d * sizeof(double));
        if (shift) {
            for (Py_ssize_t i = 0; i < M; i++) {
                apts[3 * i] = pts[3 * i];
                apts[3 * i + 1] = pts[3 * i + 1];
                apts[3 * i + 2] = pts[3 * i + 2] + ground_height(&ground, pts[3 * i], pts[3 * i + 1]);
            }
            path_cost(&s, apts, pts, M, out + p, P, 1);
        } else if (terrain) {
            path_cost(&s, pts, pts, M, out + p, P, 1);
        } else {
            path_cost(&s, pts, pts, M, out + p, P, 0);
        }
    }
    Py_END_ALLOW_THREADS
    if (pts != stack)
        PyMem_RawFree(pts);
    PyMem_RawFree(tbuf);
    release_all(a, N_ALL);
    Py_RETURN_NONE;
fail:
    release_all(a, N_ALL);
    return NULL;
}

/* ------------------------------------------------------------------ segments and footprints */

/* segment_polygons(a, b, seg, prism, prisms, edges, d, inside)
 * For each pair i, the segment a[seg[i]]-b[seg[i]] (a, b (N, 2)) against footprint prism[i]
 * of prisms (Q, 10) / edges (E, 4) (the layout of path_terms): its distance into d[i] and
 * the share of it inside the footprint into inside[i] (segment_polygon above;
 * swarmpath.airspace.segments.PrismSet.distance is the numpy reference). */
static int get_buffer(PyObject *obj, Arg *arg, const char *name, char kind, Py_ssize_t itemsize, int writable);

static PyObject *py_segment_polygons(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    enum { A, B, SEG, PRISM, ROWS, EDGES, D, INSIDE, N_BUF };
    Arg a[N_BUF];
    memset(a, 0, sizeof(a));
    if (check_args(nargs, N_BUF, "segment_polygons") < 0)
        return NULL;
    if (get_array(args[A], &a[A], "a", 2, 0) < 0 || get_array(args[B], &a[B], "b", 2, 0) < 0
        || get_buffer(args[SEG], &a[SEG], "seg", 'i', 8, 0) < 0 || get_buffer(args[PRISM], &a[PRISM], "prism", 'i', 8, 0) < 0
        || get_array(args[ROWS], &a[ROWS], "prisms", 2, 0) < 0 || get_array(args[EDGES], &a[EDGES], "edges", 2, 0) < 0
        || get_array(args[D], &a[D], "d", 1, 1) < 0 || get_array(args[INSIDE], &a[INSIDE], "inside", 1, 1) < 0)
        goto fail;
    const Py_ssize_t N = dim(&a[A], 0), M = a[SEG].view.len / 8, Q = dim(&a[ROWS], 0), E = dim(&a[EDGES], 0);
    if (dim(&a[A], 1) != 2 || dim(&a[B], 0) != N || dim(&a[B], 1) != 2 || a[PRISM].view.len / 8 != M
        || dim(&a[ROWS], 1) != 10 || dim(&a[EDGES], 1) != 4 || size(&a[D]) != M || size(&a[INSIDE]) != M) {
        PyErr_SetString(PyExc_ValueError, "segment_polygons: array shapes do not match");
        goto fail;
    }
    const long long *seg = (const long long *)a[SEG].view.buf, *prism = (const long long *)a[PRISM].view.buf;
    const double *rows = dbl(&a[ROWS]);
    Py_ssize_t most = 0;
    for (Py_ssize_t q = 0; q < Q; q++) {
        const double first = rows[10 * q + Q_FIRST], count = rows[10 * q + Q_COUNT];
        if (!(first >= 0.0) || !(count >= 1.0) || first + count > (double)E) {
            PyErr_SetString(PyExc_ValueError, "prisms: a footprint's edges lie outside edges");
            goto fail;
        }
        most = MAX(most, (Py_ssize_t)count);
    }
    for (Py_ssize_t i = 0; i < M; i++)
        if (seg[i] < 0 || seg[i] >= N || prism[i] < 0 || prism[i] >= Q) {
            PyErr_SetString(PyExc_ValueError, "segment_polygons: an index is out of range");
            goto fail;
        }
    double *tbuf = PyMem_RawMalloc((most + 1) * sizeof(double));
    if (!tbuf) {
        PyErr_NoMemory();
        goto fail;
    }
    const double *pa = dbl(&a[A]), *pb = dbl(&a[B]), *edges = dbl(&a[EDGES]);
    double *d = dbl(&a[D]), *inside = dbl(&a[INSIDE]);
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < M; i++) {
        const Py_ssize_t s = (Py_ssize_t)seg[i];
        const double *g = rows + 10 * prism[i];
        d[i] = segment_polygon(pa[2 * s], pa[2 * s + 1], pb[2 * s], pb[2 * s + 1], edges + 4 * (Py_ssize_t)g[Q_FIRST],
                               (Py_ssize_t)g[Q_COUNT], tbuf, &inside[i]);
    }
    Py_END_ALLOW_THREADS
    PyMem_RawFree(tbuf);
    release_all(a, N_BUF);
    Py_RETURN_NONE;
fail:
    release_all(a, N_BUF);
    return NULL;
}

/* ------------------------------------------------------------------ Dijkstra */

/* An integer (int64) or byte buffer: like get_array, for other formats. */
static int get_buffer(PyObject *obj, Arg *arg, const char *name, char kind, Py_ssize_t itemsize, int writable)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &arg->view, flags) < 0) {
        PyErr_Format(PyExc_TypeError, "%s: expected a C-contiguous%s array", name, writable ? " writable" : "");
        return -1;
    }
    arg->held = 1;
    const char *fmt = arg->view.format ? arg->view.format : "B";
    if (*fmt == '=' || *fmt == '@' || (PY_LITTLE_ENDIAN && *fmt == '<'))
        fmt++;
    int ok = arg->view.itemsize == itemsize && fmt[1] == '\0';
    if (kind == 'i')
        ok = ok && (fmt[0] == 'q' || fmt[0] == 'l');
    else
        ok = ok && (fmt[0] == 'B' || fmt[0] == '?' || fmt[0] == 'b');
    if (!ok) {
        PyErr_Format(PyExc_TypeError, "%s: expected an %s array", name, kind == 'i' ? "int64" : "8-bit");
        return -1;
    }
    return 0;
}

typedef struct {
    double d;
    Py_ssize_t v;
} HeapItem;

/* heapq's order on (d, v) tuples: the smaller distance, then the smaller node */
static int heap_less(double d1, Py_ssize_t v1, double d2, Py_ssize_t v2)
{
    return d1 < d2 || (d1 == d2 && v1 < v2);
}

static void heap_push(HeapItem *h, Py_ssize_t *n, double d, Py_ssize_t v)
{
    Py_ssize_t i = (*n)++;
    while (i > 0) {
        Py_ssize_t parent = (i - 1) / 2;
        if (!heap_less(d, v, h[parent].d, h[parent].v))
            break;
        h[i] = h[parent];
        i = parent;
    }
    h[i].d = d;
    h[i].v = v;
}

static HeapItem heap_pop(HeapItem *h, Py_ssize_t *n)
{
    HeapItem top = h[0], last = h[--(*n)];
    Py_ssize_t i = 0;
    for (;;) {
        Py_ssize_t c = 2 * i + 1;
        if (c >= *n)
            break;
        if (c + 1 < *n && heap_less(h[c + 1].d, h[c + 1].v, h[c].d, h[c].v))
            c++;
        if (!heap_less(h[c].d, h[c].v, last.d, last.v))
            break;
        h[i] = h[c];
        i = c;
    }
    if (*n > 0)
        h[i] = last;
    return top;
}

/* dijkstra(indptr, nbr, weight, eid, forbidden, source, target, dist, pred_node, pred_edge)
 * Shortest paths on an undirected graph in CSR form (every edge listed from both ends):
 * node u's neighbours are nbr[indptr[u]:indptr[u + 1]] with lengths weight[...] and edge
 * ids eid[...]; forbidden (E,) bytes, nonzero = the edge is not used; target < 0: every
 * node. Writes dist (V,) (inf where unreached), pred_node and pred_edge (V,) (-1: none).
 * Ties are broken as swarmpath.routes' heapq code breaks them (the smaller node first). */
static PyObject *py_dijkstra(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    enum { INDPTR, NBR, WEIGHT, EID, FORBID, DIST, PNODE, PEDGE, N_BUF };
    Arg a[N_BUF];
    memset(a, 0, sizeof(a));
    if (check_args(nargs, 10, "dijkstra") < 0)
        return NULL;
    const Py_ssize_t source = PyLong_AsSsize_t(args[5]);
    const Py_ssize_t target = PyLong_AsSsize_t(args[6]);
    if (PyErr_Occurred())
        return NULL;
    if (get_buffer(args[0], &a[INDPTR], "indptr", 'i', 8, 0) < 0 || get_buffer(args[1], &a[NBR], "nbr", 'i', 8, 0) < 0
        || get_array(args[2], &a[WEIGHT], "weight", 1, 0) < 0 || get_buffer(args[3], &a[EID], "eid", 'i', 8, 0) < 0
        || get_buffer(args[4], &a[FORBID], "forbidden", 'b', 1, 0) < 0
        || get_array(args[7], &a[DIST], "dist", 1, 1) < 0
        || get_buffer(args[8], &a[PNODE], "pred_node", 'i', 8, 1) < 0
        || get_buffer(args[9], &a[PEDGE], "pred_edge", 'i', 8, 1) < 0)
        goto fail;
    const Py_ssize_t V = size(&a[DIST]), M = a[NBR].view.len / 8, E = a[FORBID].view.len;
    const long long *indptr = (const long long *)a[INDPTR].view.buf, *nbr = (const long long *)a[NBR].view.buf;
    const long long *eid = (const long long *)a[EID].view.buf;
    const unsigned char *forbidden = (const unsigned char *)a[FORBID].view.buf;
    const double *w = dbl(&a[WEIGHT]);
    double *dist = dbl(&a[DIST]);
    long long *pnode = (long long *)a[PNODE].view.buf, *pedge = (long long *)a[PEDGE].view.buf;
    if (a[INDPTR].view.len / 8 != V + 1 || size(&a[WEIGHT]) != M || a[EID].view.len / 8 != M
        || a[PNODE].view.len / 8 != V || a[PEDGE].view.len / 8 != V || source < 0 || source >= V || target >= V
        || indptr[0] != 0 || indptr[V] != M) {
        PyErr_SetString(PyExc_ValueError, "dijkstra: arrays do not describe one graph");
        goto fail;
    }
    for (Py_ssize_t i = 0; i < M; i++)
        if (nbr[i] < 0 || nbr[i] >= V || eid[i] < 0 || eid[i] >= E) {
            PyErr_SetString(PyExc_ValueError, "dijkstra: a neighbour or edge id is out of range");
            goto fail;
        }
    HeapItem *heap = PyMem_RawMalloc((M + 1) * sizeof(HeapItem));
    unsigned char *done = PyMem_RawCalloc(V, 1);
    if (!heap || !done) {
        PyMem_RawFree(heap);
        PyMem_RawFree(done);
        PyErr_NoMemory();
        goto fail;
    }
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t v = 0; v < V; v++) {
        dist[v] = INFINITY;
        pnode[v] = -1;
        pedge[v] = -1;
    }
    Py_ssize_t n = 0;
    dist[source] = 0.0;
    heap_push(heap, &n, 0.0, source);
    while (n > 0) {
        HeapItem it = heap_pop(heap, &n);
        const Py_ssize_t u = it.v;
        if (done[u])
            continue;
        done[u] = 1;
        if (u == target)
            break;
        for (long long k = indptr[u]; k < indptr[u + 1]; k++) {
            const Py_ssize_t v = (Py_ssize_t)nbr[k];
            if (done[v] || forbidden[eid[k]])
                continue;
            const double nd = it.d + w[k];
            if (nd < dist[v]) {
                dist[v] = nd;
                pnode[v] = u;
                pedge[v] = eid[k];
                heap_push(heap, &n, nd, v);
            }
        }
    }
    Py_END_ALLOW_THREADS
    PyMem_RawFree(heap);
    PyMem_RawFree(done);
    release_all(a, N_BUF);
    Py_RETURN_NONE;
fail:
    release_all(a, N_BUF);
    return NULL;
}

/* ------------------------------------------------------------------ IPSOBOA */

static PyObject *py_ipsoboa_move(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    /* arguments: X, V, pbest, g, f, u, Xn, w1, w2, p_switch, c1, c2, lb, ub */
    enum { X, V, PBEST, G, F, U, XN, LB, UB, N_ARRAYS };
    Arg a[N_ARRAYS];
    memset(a, 0, sizeof(a));
    double w1, w2, p_switch, c1, c2;
    if (check_args(nargs, 14, "ipsoboa_move") < 0)
        return NULL;
    if (get_array(args[0], &a[X], "X", 2, 0) < 0
        || get_array(args[1], &a[V], "V", 2, 1) < 0
        || get_array(args[2], &a[PBEST], "pbest", 2, 0) < 0
        || get_array(args[3], &a[G], "g", 1, 0) < 0
        || get_array(args[4], &a[F], "f", 1, 0) < 0
        || get_array(args[5], &a[U], "u", 1, 0) < 0
        || get_array(args[6], &a[XN], "Xn", 2, 1) < 0
        || get_double(args[7], &w1, "w1") < 0
        || get_double(args[8], &w2, "w2") < 0
        || get_double(args[9], &p_switch, "p_switch") < 0
        || get_double(args[10], &c1, "c1") < 0
        || get_double(args[11], &c2, "c2") < 0
        || get_array(args[12], &a[LB], "lb", 1, 0) < 0
        || get_array(args[13], &a[UB], "ub", 1, 0) < 0)
        goto fail;
    const Py_ssize_t N = dim(&a[X], 0), d = dim(&a[X], 1), nd = N * d;
    if (N < 2 || size(&a[V]) != nd || size(&a[PBEST]) != nd || size(&a[XN]) != nd || size(&a[G]) != d
        || size(&a[F]) != N || size(&a[U]) != 5 * N + 2 * nd || size(&a[LB]) != d || size(&a[UB]) != d) {
        PyErr_SetString(PyExc_ValueError, "ipsoboa_move: array shapes do not match X (N >= 2, d)");
        goto fail;
    }
    const double *x = dbl(&a[X]), *pbest = dbl(&a[PBEST]), *g = dbl(&a[G]), *f = dbl(&a[F]), *u = dbl(&a[U]);
    const double *lb = dbl(&a[LB]), *ub = dbl(&a[UB]);
    double *v = dbl(&a[V]), *xn = dbl(&a[XN]);
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < N; i++) {
        const double r = u[i], r2 = u[N + i];
        /* random_partners: j uniform, k uniform over the other N - 1 indices */
        Py_ssize_t j = (Py_ssize_t)(u[3 * N + i] * (double)N);
        Py_ssize_t k = (Py_ssize_t)(u[4 * N + i] * (double)(N - 1));
        if (j > N - 1)
            j = N - 1;
        if (k > N - 2)
            k = N - 2;
        if (k >= j)
            k += 1;
        const double fi = f[i];
        const double a_glob = w1 - 2.0 * fi;
        const double b_glob = r2 * fi;
        const int glob = r < p_switch;
        for (Py_ssize_t c = 0; c < d; c++) {
            const double xc = x[i * d + c];
            const double q1 = u[5 * N + i * d + c];
            const double q2 = u[5 * N + nd + i * d + c];
            const double vc = w1 * v[i * d + c] + c1 * q1 * (pbest[i * d + c] - xc) + c2 * q2 * (g[c] - xc);
            v[i * d + c] = vc;
            double y;
            if (glob)
                y = a_glob * xc + b_glob * (pbest[i * d + c] + g[c]);
            else
                y = w2 * xc + (r2 * x[j * d + c] - x[k * d + c]) * fi + vc;
            if (y < lb[c])
                y = lb[c];
            if (y > ub[c])
                y = ub[c];
            xn[i * d + c] = y;
        }
    }
    Py_END_ALLOW_THREADS
    release_all(a, N_ARRAYS);
    Py_RETURN_NONE;
fail:
    release_all(a, N_ARRAYS);
    return NULL;
}

static PyObject *py_ipsoboa_best(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    enum { X, F, PBEST, PCOST, N_ARRAYS };
    Arg a[N_ARRAYS];
    memset(a, 0, sizeof(a));
    if (check_args(nargs, N_ARRAYS, "ipsoboa_best") < 0)
        return NULL;
    if (get_array(args[X], &a[X], "X", 2, 0) < 0
        || get_array(args[F], &a[F], "F", 1, 0) < 0
        || get_array(args[PBEST], &a[PBEST], "pbest", 2, 1) < 0
        || get_array(args[PCOST], &a[PCOST], "pcost", 1, 1) < 0)
        goto fail;
    const Py_ssize_t N = dim(&a[X], 0), d = dim(&a[X], 1);
    if (N < 1 || size(&a[F]) != N || size(&a[PCOST]) != N || size(&a[PBEST]) != N * d) {
        PyErr_SetString(PyExc_ValueError, "ipsoboa_best: array shapes do not match X");
        goto fail;
    }
    const double *x = dbl(&a[X]), *F_ = dbl(&a[F]);
    double *pbest = dbl(&a[PBEST]), *pcost = dbl(&a[PCOST]);
    Py_ssize_t best = 0;
    for (Py_ssize_t i = 0; i < N; i++) {
        if (F_[i] < pcost[i]) {  /* strict improvement */
            pcost[i] = F_[i];
            memcpy(pbest + i * d, x + i * d, d * sizeof(double));
        }
        if (pcost[i] < pcost[best])
            best = i;
    }
    release_all(a, N_ARRAYS);
    return PyLong_FromSsize_t(best);
fail:
    release_all(a, N_ARRAYS);
    return NULL;
}

/* ------------------------------------------------------------------ module */

static PyMethodDef methods[] = {
    {"path_terms", (PyCFunction)(void (*)(void))py_path_terms, METH_FASTCALL,
     "path_terms(X, ends, cyl, radar, params, out, clearance_too, prisms, edges[, ground, grid, pyramid, levels]): "
     "every cost term of the paths X, and whether each is feasible (1.0 / 0.0), into out (8, P), "
     "or (9, P) over terrain (row 8: the lowest height above the ground)."},
    {"segment_polygons", (PyCFunction)(void (*)(void))py_segment_polygons, METH_FASTCALL,
     "segment_polygons(a, b, seg, prism, prisms, edges, d, inside): distance and share inside of each "
     "(segment, footprint) pair."},
    {"dijkstra", (PyCFunction)(void (*)(void))py_dijkstra, METH_FASTCALL,
     "dijkstra(indptr, nbr, weight, eid, forbidden, source, target, dist, pred_node, pred_edge): shortest "
     "paths from source on an undirected CSR graph, forbidden edges left out."},
    {"ipsoboa_move", (PyCFunction)(void (*)(void))py_ipsoboa_move, METH_FASTCALL,
     "ipsoboa_move(X, V, pbest, g, f, u, Xn, w1, w2, p_switch, c1, c2, lb, ub): one IPSOBOA move; "
     "V updated in place, the new positions written to Xn."},
    {"ipsoboa_best", (PyCFunction)(void (*)(void))py_ipsoboa_best, METH_FASTCALL,
     "ipsoboa_best(X, F, pbest, pcost) -> int: copy strictly improved rows into pbest/pcost; "
     "the index of the lowest pcost."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_ckernel",
    "Compiled path cost and IPSOBOA loops (C, built at install; see _ckernel.c).", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__ckernel(void) { return PyModule_Create(&module); }
