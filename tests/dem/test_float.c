/* Shape, mass, inertia; floating draft; the damped free heave (docs/model.md (part 3)). */
#include "dem_test_util.h"
#include "ij_test.h"

#define SCENE_YAML                                                                         \
    "name: float\nseed: 3\n"                                                               \
    "time: {duration: 10, dt_couple: 0.1}\n"                                               \
    "channel: {shape: rectangular, length: 30, spacing: 3, slope: 0, z_downstream: 100,"   \
    " manning_n: 0.03, bottom_width: 30, bank_height: 12}\n"                               \
    "ice:\n"                                                                               \
    "  numerics: {dt: 0.002, buoyancy_azimuth: 32}\n"                                                          \
    "  drag: {cd_normal: %s, cd_tangential: %s}\n"                                         \
    "  heave: {added_mass: 1, radiation: 1}\n"                                                \
    "prescribed_flow: {stage: 105.0}\n"

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    char yaml[2048];

    /* --- shape: volume from the paper's formula, mass from Table 1 -------- */
    double V = dem_shape_volume(T1_R1, T1_R2);
    /* 2.886 m^3 and 2598 kg are the paper/DESIGN figures, rounded: 1e-3 rel */
    IJ_CHECK_REL(V, 2.886, 1e-3);
    IJ_CHECK_REL(900 * V, 2598, 1e-3);
    /* independent: volume by integrating the cross-section (Simpson, 2e4
     * intervals: error far below 1e-9 rel) */
    IJ_CHECK_REL(V, floe_vol_below(T1_R1, T1_R2, T1_R2), 1e-9);

    /* inertia: midpoint quadrature over the meridian section (r, z), 2000^2
     * cells: error ~1e-6 rel, so 1e-5 */
    {
        double I1, I3, R1 = T1_R1, R2 = T1_R2;
        dem_shape_inertia(R1, R2, &I1, &I3);
        int N = 2000;
        double rm = R1 + R2, i3 = 0, zz = 0;
        for (int a = 0; a < N; a++) {
            double r = (a + 0.5) * rm / N;
            for (int b = 0; b < N; b++) {
                double z = -R2 + (b + 0.5) * 2 * R2 / N;
                double s = r - R1;
                if (s > 0 && s * s + z * z > R2 * R2) continue;
                double dV = 2 * M_PI * r * (rm / N) * (2 * R2 / N);
                i3 += r * r * dV;
                zz += z * z * dV;
            }
        }
        IJ_CHECK_REL(I3, i3, 1e-4);
        IJ_CHECK_REL(I1, 0.5 * i3 + zz, 1e-4);
    }

    /* --- buoyancy of held floes at many waterlines, flat and tilted --------
     * Flat: against the Simpson integral of the cross-section (the quadrature
     * splits at the waterline kinks and integrates the rim pieces in closed
     * form: exact up to round-off; 1e-9 m^3 covers the Simpson reference
     * (2e4 intervals); a Gauss rule on the rim would be 1.1e-5 m^3 off
     * here, so the check tells the closed form from it).
     * Tilted 20 deg: against a 3-D midpoint count of the shape below the
     * water plane (200^3 cells: the count moves by < 1e-4 rel and < 0.1 mm
     * from 160^3 to 240^3) for force and righting moment. The scene uses 32
     * azimuthal rays here; the default 8 are 0.13 % / 3.5 mm off for this
     * sliver case (docs/model.md (part 3)). */
    {
        char y2[2048];
        snprintf(y2, sizeof y2, SCENE_YAML, "1.17", "0.1");
        dem_fixture g;
        if (fixture_open(&g, y2) != 0) return 1;
        dem_set_uniform_water(g.d, 105.0, 0.0, 0.0, 0.0);
        double tilt = 20 * M_PI / 180;
        int k = 0, ids[18];
        double zws[9] = {-0.28, -0.2, -0.12, -0.04, 0.0, 0.06, 0.14, 0.22, 0.28};
        for (int t = 0; t < 2; t++)
            for (int m = 0; m < 9; m++, k++) {
                ij_quat qq = t ? q4_axis_angle(v3(0, 1, 0), tilt) : q4(1, 0, 0, 0);
                ids[k] = dem_add_floe(g.d, T1_D, T1_H, v3(1.5 + 3.2 * (k % 9), -6 + 8 * t, 105.0 - zws[m]),
                                      v3(0, 0, 0), qq, v3(0, 0, 0));
                dem_hold_floe(g.d, dem_find(g.d, ids[k]), 1);
            }
        dem_step(g.d);
        for (int m = 0; m < 9; m++) {
            /* indices change when the list is rebuilt (spatial order): look up by id */
            ij_vec3 F = dem_floe_force(g.d, dem_find(g.d, ids[m]), DEM_F_BUOYANCY);
            IJ_CHECK_ABS(F.z / (1000 * 9.81), floe_vol_below(T1_R1, T1_R2, zws[m]), 1e-9);
        }
        /* tilted: independent 3-D count. Body frame: inside if r <= R1 and
         * |z| <= R2, or (r - R1)^2 + z^2 <= R2^2; world z = x sin(t) + z cos(t)
         * relative to the centre (rotation about y by t). */
        for (int m = 1; m < 9; m += 3) {
            int N = 200;
            double L = T1_R1 + T1_R2, hx = 2 * L / N, hz = 2 * T1_R2 / N, Vs = 0, Mx = 0;
            for (int a = 0; a < N; a++) {
                double x = -L + (a + 0.5) * hx;
                for (int b = 0; b < N; b++) {
                    double yy = -L + (b + 0.5) * hx, r = sqrt(x * x + yy * yy);
                    if (r > L) continue;
                    for (int c = 0; c < N; c++) {
                        double z = -T1_R2 + (c + 0.5) * hz;
                        if (r > T1_R1 && (r - T1_R1) * (r - T1_R1) + z * z > T1_R2 * T1_R2) continue;
                        double zw_ = -x * sin(tilt) + z * cos(tilt); /* world height above the centre */
                        double xw = x * cos(tilt) + z * sin(tilt);
                        if (zw_ > zws[m]) continue;
                        double dV = hx * hx * hz;
                        Vs += dV;
                        Mx += dV * xw; /* lever arm along world x */
                    }
                }
            }
            int idx = dem_find(g.d, ids[9 + m]);
            ij_vec3 F = dem_floe_force(g.d, idx, DEM_F_BUOYANCY);
            IJ_CHECK_REL(F.z / (1000 * 9.81), Vs, 5e-4);
            /* moment of buoyancy about the centre, y component: -x_b F_z
             * (torque = r x F with F = (0, 0, Fz): tau_y = -x Fz) */
            double xb = Mx / Vs;
            printf("tilted, waterline %+.2f m: V_sub %.5f (count %.5f), x_b %.5f m (count %.5f)\n", zws[m],
                   F.z / (1000 * 9.81), Vs, -dem_floe_fluid_torque(g.d, idx).y / F.z, xb);
            /* torque (dx, dy, dz) x (0, 0, Fz) has y component -dx Fz */
            double xb_code = -dem_floe_fluid_torque(g.d, idx).y / F.z;
            /* centroid: 0.5 mm (count error < 0.1 mm, 32-ray trapezoid ~0.1 mm) */
            IJ_CHECK_ABS(xb_code, xb, 5e-4);
        }
        fixture_close(&g);
    }

    /* --- draft: solve rho_w V_sub(zw) = rho_i V by bisection, independent ---- */
    double lo = -T1_R2, hi = T1_R2;
    for (int it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        if (1000 * floe_vol_below(T1_R1, T1_R2, mid) < 900 * V) lo = mid;
        else hi = mid;
    }
    double zw = 0.5 * (lo + hi); /* waterline above the floe centre */
    double Awl = floe_area_at(T1_R1, T1_R2, zw);

    /* settle with drag on (it damps the heave) */
    snprintf(yaml, sizeof yaml, SCENE_YAML, "1.17", "0.1");
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) return 1;
    dem_set_uniform_water(f.d, 105.0, 0.0, 0.0, 0.0);
    dem_add_floe(f.d, T1_D, T1_H, v3(15, 0, 105.0 - zw + 0.02), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
    for (int k = 0; k < 400; k++) dem_advance(f.d, dem_time(f.d) + 0.1);
    /* mean over 4 heave periods: the slowly decaying oscillation averages out */
    double Tq = 2 * M_PI * sqrt(900 * V / (1000 * 9.81 * Awl)), zsum = 0;
    int nz = (int)floor(4 * Tq / dem_dt(f.d) + 0.5);
    ij_vec3 x;
    for (int k = 0; k < nz; k++) {
        dem_step(f.d);
        dem_floe_state(f.d, 0, &x, NULL, NULL, NULL);
        zsum += x.z;
    }
    x.z = zsum / nz;
    /* Tolerance 0.2 mm: the buoyancy quadrature splits every ray at the
     * waterline kinks (volume error < 1e-5 m^3 -> < 0.01 mm of draft); the rest
     * is what is left of the decaying heave after averaging over 4 periods. */
    IJ_CHECK_ABS(x.z, 105.0 - zw, 2e-4);
    fixture_close(&f);

    /* --- free heave without drag: the damped oscillator of the heave model -----
     * (docs/model.md (part 3) "Heave"), its constants computed here from
     * the formulas of the docs: added mass m_a = (4/3) rho_w a^3 (C_a = 1 in
     * the scene),
     * radiation damping B = rho_w w0^3 A^2 / (2 g) [2 J1(ka)/(ka)]^2 e^(-2 k d)
     * (C_r = 1) with a = R1 + R2, A = pi a^2, w0^2 = rho_w g A / (m + m_a),
     * k = w0^2 / g, d = 0.9 x thickness; J1 by its power series (not libm's
     * j1). The restoring stiffness is the true waterplane's, rho_w g A_wl.
     * Released at rest 1 cm above its draft:
     *   z(t) = z0 e^(-zeta wn t) (cos wd t + zeta wn / wd sin wd t),
     *   wn^2 = rho_w g A_wl / (m + m_a), zeta = B / (2 sqrt(rho_w g A_wl (m + m_a))),
     *   wd = wn sqrt(1 - zeta^2): extrema at t = n pi / wd, of ratio
     *   exp(-pi zeta / sqrt(1 - zeta^2)) one to the next. */
    snprintf(yaml, sizeof yaml, SCENE_YAML, "0", "0");
    if (fixture_open(&f, yaml) != 0) return 1;
    dem_set_uniform_water(f.d, 105.0, 0.0, 0.0, 0.0);
    double zeq = 105.0 - zw;
    dem_add_floe(f.d, T1_D, T1_H, v3(15, 0, zeq + 0.01), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
    double m = 900 * V, ra = T1_R1 + T1_R2, Ad = M_PI * ra * ra, ma = 4.0 / 3.0 * 1000 * ra * ra * ra;
    double w02 = 1000 * 9.81 * Ad / (m + ma), ka = w02 / 9.81 * ra, j1s = 0, term = 0.5 * ka;
    for (int n = 0; n < 30; n++) { /* J1(x) = sum (-1)^n (x/2)^(2n+1) / (n! (n+1)!) */
        j1s += term;
        term *= -(0.25 * ka * ka) / ((n + 1.0) * (n + 2.0));
    }
    double fkr = 2 * j1s / ka, B = 1000 * w02 * sqrt(w02) * Ad * Ad / (2 * 9.81) * fkr * fkr *
                                   exp(-2 * w02 / 9.81 * 0.9 * T1_H);
    double kh = 1000 * 9.81 * Awl, wn = sqrt(kh / (m + ma)), zeta = B / (2 * sqrt(kh * (m + ma)));
    double wd = wn * sqrt(1 - zeta * zeta), ratio = exp(-M_PI * zeta / sqrt(1 - zeta * zeta));
    printf("heave: m %.1f kg, m_a %.1f kg, B %.1f N s/m, zeta %.4f, T_d %.4f s (no added mass: %.4f s)\n", m, ma, B,
           zeta, 2 * M_PI / wd, 2 * M_PI * sqrt(m / kh));
    double prev = 0.01, tcross[16], ext[8];
    int nc = 0, ne = 0, sgn = 1;
    double best = 0.01;
    while (dem_time(f.d) < 4 * M_PI / wd * 2 && nc < 16) {
        double t0 = dem_time(f.d);
        dem_step(f.d);
        dem_floe_state(f.d, 0, &x, NULL, NULL, NULL);
        double y = x.z - zeq;
        if ((prev > 0) != (y > 0)) { /* a crossing, linear interpolation; the extremum before it is done */
            tcross[nc++] = t0 + dem_dt(f.d) * prev / (prev - y);
            if (ne < 8) ext[ne++] = best;
            sgn = -sgn;
            best = 0;
        }
        if (sgn * y > sgn * best) best = y;
        prev = y;
    }
    IJ_CHECK(nc >= 4 && ne >= 3);
    if (nc >= 4 && ne >= 3) {
        /* the half period from crossings 1 to 3 (two half periods): 1 %
         * (the waterplane changes < 0.3 % over the 1 cm stroke; the damping
         * reads the velocity half a step old: phase 0.5 w dt ~ 3e-3 rad) */
        double Tm = tcross[2] - tcross[0];
        printf("heave: period %.4f s (closed form %.4f s); extrema %.5f %.5f %.5f m: ratios %.4f %.4f (closed "
               "form %.4f)\n", Tm, 2 * M_PI / wd, ext[0], ext[1], ext[2], -ext[1] / ext[0], -ext[2] / ext[1], ratio);
        IJ_CHECK_REL(Tm, 2 * M_PI / wd, 0.01);
        /* the decay of successive extrema: 3 % of the ratio (the sampled
         * extremum is within (w dt)^2 / 8 < 1e-5 of the true one; the
         * waterplane's change over the stroke and the buoyancy quadrature,
         * < 0.01 mm on an extremum of 1.5 mm) */
        IJ_CHECK_REL(-ext[1] / ext[0], ratio, 0.03);
        IJ_CHECK_REL(-ext[2] / ext[1], ratio, 0.03);
    }
    fixture_close(&f);
    return ij_test_finish("dem_float");
}
