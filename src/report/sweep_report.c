/* Sweep CSV, JSON and figure (see sweep_report.h). The muscle curves are drawn on the fibre's own
 * scales: strain s <-> L/L0 = 1 - s (shortening from rest length), force over its maximum, and
 * velocity over the largest measured, Hill's over its unloaded velocity (docs/dynamics.md section 7). */
#include "sweep_report.h"

#include <math.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "../units.h"
#include "plot.h"

/* parameter = netlist:NAME: one row per value of the netlist's .param NAME (SI, as the netlist
 * reads it; its unit is the netlist's business). */
static const char *const netlist_columns[] = {"stroke", "supply_J", "driver_losses_J", "fibre_losses_J",
                                              "min_margin_film", "min_margin_liquid", "min_margin_air",
                                              "charge_time_s", "closure_rel", "accepted_points", "wall_s"};
#define NETLIST_COLUMNS (sizeof netlist_columns / sizeof netlist_columns[0])

static void netlist_values(const hasel_sweep_point *p, double v[NETLIST_COLUMNS])
{
    const double x[NETLIST_COLUMNS] = {p->stroke,      p->supply_J,    p->driver_losses_J, p->fibre_losses_J,
                                       p->margin_film, p->margin_liquid, p->margin_air,    p->charge_time,
                                       p->closure_rel, (double)p->steps, p->wall_s};
    memcpy(v, x, sizeof x);
}

static int netlist_csv(FILE *fp, const hasel_scene *s, const hasel_sweep_result *r, hasel_error *err)
{
    fprintf(fp, "netlist_%s", s->sweep_netlist_param);
    for (size_t j = 0; j < NETLIST_COLUMNS; ++j) fprintf(fp, ",%s", netlist_columns[j]);
    fputc('\n', fp);
    for (size_t i = 0; i < r->n; ++i) {
        double v[NETLIST_COLUMNS];
        netlist_values(&r->points[i], v);
        fprintf(fp, "%.10g", r->points[i].value);
        for (size_t j = 0; j < NETLIST_COLUMNS; ++j) fprintf(fp, ",%.10g", v[j] + 0.0);
        fputc('\n', fp);
    }
    if (ferror(fp)) return hasel_error_set(err, HASEL_EIO, "writing sweep.csv failed");
    return HASEL_OK;
}

/* Stroke and charge time over the value on top; energies below; the margins at the bottom. */
static int netlist_plot(const hasel_scene *s, const hasel_sweep_result *r, const char *path, hasel_error *err)
{
    hasel_plot *pl = NULL;
    int st = hasel_plot_open(&pl, path, err);
    if (st != HASEL_OK) return st;
    FILE *g = hasel_plot_stream(pl);
    double xmax = 0.0, tmax = 0.0, emax = 0.0;
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sweep_point *p = &r->points[i];
        xmax = fmax(xmax, fabs(p->value));
        tmax = fmax(tmax, p->charge_time);
        emax = fmax(emax, fmax(p->supply_J, fmax(p->driver_losses_J, p->fibre_losses_J)));
    }
    double xs, ts, es;
    const char *xp = hasel_units_prefix(xmax, &xs), *tp = hasel_units_prefix(tmax, &ts), *ep = hasel_units_prefix(emax, &es);
    fprintf(g, "$d << EOD\n");
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sweep_point *p = &r->points[i];
        /* A margin that is unknown (0) is left out of its curve. */
        fprintf(g, "%.9g %.9g %.9g %.9g %.9g %.9g", xs * p->value, 100 * p->stroke, ts * p->charge_time,
                es * p->supply_J, es * p->driver_losses_J, es * p->fibre_losses_J);
        const double mg[3] = {p->margin_film, p->margin_liquid, p->margin_air};
        for (int k = 0; k < 3; ++k) {
            if (mg[k] > 0.0) fprintf(g, " %.9g", mg[k]);
            else fprintf(g, " NaN");
        }
        fputc('\n', g);
    }
    fputs("EOD\nset multiplot layout 3,1 title ", g);
    hasel_plot_put_textf(g, "Sweep of the netlist parameter %s (%s)", s->sweep_netlist_param, s->name);
    fputs(" noenhanced\nset grid\nset key outside right\nset datafile missing 'NaN'\n", g);
    fprintf(g, "set ylabel 'stroke (%%)'\nset y2label 'charge time (%ss)'\nset ytics nomirror\nset y2tics\n"
               "plot $d u 1:2 w lp lw 2 pt 7 t 'stroke', $d u 1:3 axes x1y2 w lp lw 2 pt 5 t 'charge time (90 %%)'\n"
               "unset y2tics\nunset y2label\nset ytics mirror\n",
            tp);
    fprintf(g, "set ylabel 'energy (%sJ)'\nplot $d u 1:4 w lp lw 2 pt 7 t 'supply', $d u 1:5 w lp lw 2 pt 5 t 'driver losses', "
               "$d u 1:6 w lp lw 2 pt 9 t 'fibre losses'\n",
            ep);
    char xunit[32] = "";
    if (xp[0] != '\0') snprintf(xunit, sizeof xunit, " / 1e%+d", (int)lround(-log10(xs)));
    fputs("set xlabel ", g);
    hasel_plot_put_textf(g, "%s%s", s->sweep_netlist_param, xunit);
    fputs(" noenhanced\nset ylabel 'smallest margin'\nset logscale y\n"
          "plot $d u 1:7 w lp lw 2 pt 7 t 'film', $d u 1:8 w lp lw 2 pt 5 t 'liquid', $d u 1:9 w lp lw 2 pt 9 t 'air', "
          "1 w l dt 2 lc rgb 'black' t 'breakdown'\nunset multiplot\n", g);
    return hasel_plot_close(pl, err);
}

static const char *const parameter_names[] = {"load_force_N", "voltage_V", "mass_kg", "scale", "rtol", "max_step_s", "netlist"};
static const char *const record_names[] = {"static_strain", "shortening_velocity", "ringdown", "accuracy"};

int hasel_report_sweep_csv(FILE *fp, const hasel_scene *s, const hasel_sweep_result *r, hasel_error *err)
{
    if (s->sweep_parameter == HASEL_SWEEP_NETLIST) return netlist_csv(fp, s, r, err);
    fprintf(fp, "sweep_%s,load_force_N,static_strain,shortening_velocity_m_s,reference_reached,damping_ratio,"
                "frequency_fft_Hz,frequency_peaks_Hz,ringdown_ok,balance_error_rel,steps,wall_s,rhs_evals,"
                "strain_error_l2,force_error_l2,log_decrement,impacts,impact_loss_J,damping_loss_J,velocity_strain,isometric_force_N,"
                "lens_mode_Hz,lens_mode_damping_ratio\n",
            parameter_names[s->sweep_parameter]);
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sweep_point *p = &r->points[i];
        /* A decay with impacts in it has no damping ratio: its log decrement is kept, and the
         * damping_ratio field is left empty (docs/dynamics.md section 7). */
        /* A response that did not ring (ringdown_ok 0) has none of the ring's figures: empty fields. */
        char zeta[32] = "", ffft[32] = "", fpk[32] = "", logdec[32] = "";
        if (p->ring_ok && p->ring_impacts == 0) snprintf(zeta, sizeof zeta, "%.6g", p->ring.damping_ratio);
        else if (!p->ring_ok && s->sweep_record != HASEL_RECORD_RINGDOWN) snprintf(zeta, sizeof zeta, "0");
        if (p->ring_ok) {
            snprintf(ffft, sizeof ffft, "%.6g", p->ring.frequency_fft);
            snprintf(fpk, sizeof fpk, "%.6g", p->ring.frequency_peaks);
            snprintf(logdec, sizeof logdec, "%.6g", p->ring.log_decrement);
        } else if (s->sweep_record != HASEL_RECORD_RINGDOWN) {
            snprintf(ffft, sizeof ffft, "0");
            snprintf(fpk, sizeof fpk, "0");
            snprintf(logdec, sizeof logdec, "0");
        }
        /* The lens's own lowest mode (ring-down sweeps, when the films are tensioned): empty otherwise. */
        char lens_f[32] = "", lens_z[32] = "";
        if (p->lens_found) {
            snprintf(lens_f, sizeof lens_f, "%.6g", p->lens_frequency);
            snprintf(lens_z, sizeof lens_z, "%.6g", p->lens_damping);
        }
        fprintf(fp, "%.10g,%.10g,%.10g,%.10g,%d,%s,%s,%s,%d,%.3g,%ld,%.4g,%ld,%.4g,%.4g,%s,%ld,%.6g,%.6g,%.6g,%.6g,%s,%s\n",
                p->value, p->load_force, p->static_strain + 0.0, p->velocity + 0.0, p->reached, zeta, ffft, fpk,
                p->ring_ok, p->balance_error_rel, p->steps, p->wall_s, p->rhs_evals, p->error_l2, p->error_force,
                logdec, p->ring_impacts, p->impact_loss, p->damping_loss, p->velocity_strain, p->isometric_force, lens_f,
                lens_z);
    }
    if (ferror(fp)) return hasel_error_set(err, HASEL_EIO, "writing sweep.csv failed");
    return HASEL_OK;
}

void hasel_report_sweep_json_fill(void *object, const hasel_scene *s, const hasel_sweep_result *r)
{
    cJSON *root = object;
    cJSON *sw = cJSON_AddObjectToObject(root, "sweep");
    if (s->sweep_parameter == HASEL_SWEEP_NETLIST) {
        char name[80];
        snprintf(name, sizeof name, "netlist:%s", s->sweep_netlist_param);
        cJSON_AddStringToObject(sw, "parameter", name);
        cJSON_AddNumberToObject(sw, "points", (double)r->n);
        cJSON *arr = cJSON_AddArrayToObject(sw, "values");
        for (size_t i = 0; i < r->n; ++i) {
            cJSON *o = cJSON_CreateObject();
            double v[NETLIST_COLUMNS];
            netlist_values(&r->points[i], v);
            cJSON_AddNumberToObject(o, "value", r->points[i].value);
            for (size_t j = 0; j < NETLIST_COLUMNS; ++j) {
                const int margin = strncmp(netlist_columns[j], "min_margin", 10) == 0;
                if (isfinite(v[j]) && !(margin && v[j] == 0.0)) cJSON_AddNumberToObject(o, netlist_columns[j], v[j]);
                else cJSON_AddNullToObject(o, netlist_columns[j]);
            }
            cJSON_AddItemToArray(arr, o);
        }
        return;
    }
    cJSON_AddStringToObject(sw, "parameter", parameter_names[s->sweep_parameter]);
    cJSON_AddStringToObject(sw, "record", record_names[s->sweep_record]);
    cJSON_AddNumberToObject(sw, "points", (double)r->n);
    cJSON_AddNumberToObject(sw, "blocked_force_N", r->blocked_force);
    double worst = 0.0, wall = 0.0, zeta = 0.0, freq = 0.0, impact_loss = 0.0, damping_loss = 0.0;
    size_t rings = 0, damped = 0, impacted = 0;
    for (size_t i = 0; i < r->n; ++i) {
        worst = fmax(worst, r->points[i].balance_error_rel);
        wall += r->points[i].wall_s;
        if (r->points[i].ring_ok) {
            freq += r->points[i].ring.frequency_fft;
            ++rings;
            if (r->points[i].ring_impacts == 0) {
                zeta += r->points[i].ring.damping_ratio;
                ++damped;
            }
        }
        if (r->points[i].ring_impacts > 0) ++impacted;
        impact_loss += r->points[i].impact_loss;
        damping_loss += r->points[i].damping_loss;
    }
    cJSON_AddNumberToObject(sw, "worst_balance_error_rel", worst);
    cJSON_AddNumberToObject(sw, "wall_s", wall);
    if (s->sweep_record == HASEL_RECORD_ACCURACY) {
        cJSON *ac = cJSON_AddArrayToObject(sw, "accuracy");
        for (size_t i = 0; i < r->n; ++i) {
            cJSON *o = cJSON_CreateObject();
            cJSON_AddNumberToObject(o, "value", r->points[i].value);
            cJSON_AddNumberToObject(o, "strain_error_l2", r->points[i].error_l2);
            cJSON_AddNumberToObject(o, "force_error_l2", r->points[i].error_force);
            cJSON_AddNumberToObject(o, "wall_s", r->points[i].wall_s);
            cJSON_AddNumberToObject(o, "steps", (double)r->points[i].steps);
            cJSON_AddItemToArray(ac, o);
        }
        cJSON_AddNumberToObject(sw, "reference_wall_s", r->reference_wall_s);
    }
    if (s->sweep_record == HASEL_RECORD_SHORTENING_VELOCITY) {
        cJSON *fv = cJSON_AddObjectToObject(sw, "force_velocity");
        cJSON_AddStringToObject(fv, "method", "isometric clamp at reference_strain, quick release at ramp + hold/2, "
                                              "velocity at its first extremum");
        cJSON_AddNumberToObject(fv, "reference_strain", s->reference_strain);
        cJSON_AddNumberToObject(fv, "isometric_force_N", r->isometric_force);
        cJSON_AddNumberToObject(fv, "dC_dx_F_per_m", r->dcapacitance_dx);
        cJSON_AddNumberToObject(fv, "series_resistance_ohm", s->series_resistance);
    }
    if (s->sweep_record == HASEL_RECORD_RINGDOWN) {
        cJSON *rd = cJSON_AddObjectToObject(sw, "ringdown_mean");
        /* The damping ratio is the mean over the runs whose decay had no impact on a stop. */
        if (damped > 0) cJSON_AddNumberToObject(rd, "damping_ratio", zeta / damped);
        else cJSON_AddNullToObject(rd, "damping_ratio");
        if (rings > 0) cJSON_AddNumberToObject(rd, "frequency_Hz", freq / rings);
        else cJSON_AddNullToObject(rd, "frequency_Hz");
        cJSON_AddNumberToObject(rd, "runs_with_impacts", (double)impacted);
        cJSON_AddNumberToObject(rd, "impact_loss_J", impact_loss);
        cJSON_AddNumberToObject(rd, "damping_loss_J", damping_loss);
        cJSON_AddNumberToObject(rd, "paper_damping_ratio", 0.07);
        cJSON_AddNumberToObject(rd, "paper_frequency_Hz", 425.0);
        cJSON_AddNumberToObject(rd, "runs_that_rang", (double)rings);
        /* Beside them, the lens's own lowest mode (an estimate, not simulated: docs/dynamics.md 12). */
        double lf = 0.0, lz = 0.0;
        size_t lens = 0;
        for (size_t i = 0; i < r->n; ++i)
            if (r->points[i].lens_found) {
                lf += r->points[i].lens_frequency;
                lz += r->points[i].lens_damping;
                ++lens;
            }
        if (lens > 0) {
            cJSON_AddNumberToObject(rd, "lens_mode_Hz", lf / lens);
            cJSON_AddNumberToObject(rd, "lens_mode_damping_ratio", lz / lens);
        } else {
            cJSON_AddNullToObject(rd, "lens_mode_Hz");
            cJSON_AddNullToObject(rd, "lens_mode_damping_ratio");
        }
    }
}

int hasel_report_sweep_plot(const hasel_scene *s, const hasel_sweep_result *r, const hasel_muscle *mu,
                            const char *path, hasel_error *err)
{
    if (s->sweep_parameter == HASEL_SWEEP_NETLIST) return netlist_plot(s, r, path, err);
    hasel_plot *pl = NULL;
    int st = hasel_plot_open(&pl, path, err);
    if (st != HASEL_OK) return st;
    FILE *g = hasel_plot_stream(pl);
    fprintf(g, "set grid\nset key top right\n");
    if (s->sweep_record == HASEL_RECORD_RINGDOWN) {
        fprintf(g, "$d << EOD\n");
        for (size_t i = 0; i < r->n; ++i)
            if (r->points[i].ring_ok)
                fprintf(g, "%.9g %.9g %.9g %ld\n", r->points[i].value, r->points[i].ring.damping_ratio,
                        r->points[i].ring.frequency_fft, r->points[i].ring_impacts);
        fputs("EOD\nset title ", g);
        hasel_plot_put_textf(g, "Ring-down after the activation ramp (%s)", s->name);
        fputs(" noenhanced\n", g);
        fprintf(g, "set xlabel '%s' noenhanced\nset ylabel 'damping ratio'\nset y2label 'damped frequency (Hz)'\n"
                   "set ytics nomirror\nset y2tics\n",
                parameter_names[s->sweep_parameter]);
        /* A decay with impacts on a stop has no damping ratio: those points are left out. */
        fprintf(g, "plot $d u 1:($4 == 0 ? $2 : 1/0) w lp lw 2 pt 7 t 'damping ratio (log decrement, no impacts)', "
                   "$d u 1:3 axes x1y2 w lp lw 2 pt 5 t 'frequency (FFT)', "
                   "0.07 w l dt 2 t 'paper: 0.07', 425 axes x1y2 w l dt 3 t 'paper: 425 Hz'\n");
        return hasel_plot_close(pl, err);
    }
    if (s->sweep_record == HASEL_RECORD_ACCURACY) {
        /* Work-precision: error against the tight reference run over the wall time, log-log. */
        fprintf(g, "$d << EOD\n");
        for (size_t i = 0; i < r->n; ++i)
            fprintf(g, "%.9g %.9g %.9g %.9g\n", r->points[i].wall_s, fmax(r->points[i].error_l2, 1e-16),
                    fmax(r->points[i].error_force, 1e-16), r->points[i].value);
        fputs("EOD\nset title ", g);
        hasel_plot_put_textf(g, "Work-precision over %s (%s): error against rtol 1e-11", parameter_names[s->sweep_parameter],
                             s->name);
        fputs(" noenhanced\n", g);
        fprintf(g, "set logscale xy\nset format y '%%.0e'\nset xlabel 'wall time (s)'\n"
                   "set ylabel 'relative L2 error on the 2001-point grid'\n"
                   "plot $d u 1:2 w lp lw 2 pt 7 t 'strain', $d u 1:3 w lp lw 2 pt 5 t 'force', "
                   "$d u 1:2:(sprintf('%%.0e', $4)) w labels offset 1,1 font ',8' notitle\n");
        return hasel_plot_close(pl, err);
    }
    const int fv = s->sweep_record == HASEL_RECORD_SHORTENING_VELOCITY;
    double fmax = 0.0, vmax = 0.0;
    for (size_t i = 0; i < r->n; ++i) {
        fmax = fmax > r->points[i].load_force ? fmax : r->points[i].load_force;
        if (r->points[i].reached && r->points[i].velocity > vmax) vmax = r->points[i].velocity;
    }
    /* Force-velocity loads on the isometric force at the clamp, as Hill's F / F0. */
    if (fv && r->isometric_force > 0.0) fmax = r->isometric_force;
    if (!(fmax > 0.0)) fmax = 1.0;
    if (!(vmax > 0.0)) vmax = 1.0;
    fprintf(g, "$d << EOD\n");
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sweep_point *p = &r->points[i];
        if (fv && !p->reached) continue;
        fprintf(g, "%.9g %.9g\n", fv ? p->velocity / vmax : 100 * p->static_strain, p->load_force / fmax);
    }
    fprintf(g, "EOD\n$m << EOD\n");
    for (int i = 0; i <= 100; ++i) {
        double F = 0.0;
        if (fv) {
            /* Hill's curve on its own unloaded velocity v_max = F_L b / a, like the fibre's. */
            const double vmax_hill = mu->hill_b / mu->hill_a, v = vmax_hill * i / 100.0;
            if (v <= 1.0 && hasel_muscle_force_velocity(mu, 1.0, v, &F, NULL) == HASEL_OK && F >= 0.0)
                fprintf(g, "%.6g %.6g\n", v / vmax_hill, F);
        } else {
            double x = 0.8 + 0.2 * i / 100.0; /* L/L0 from 0.8 to 1 */
            if (hasel_muscle_force_length(mu, x, &F, NULL) == HASEL_OK) fprintf(g, "%.6g %.6g\n", 100 * (1 - x), F / 0.84);
        }
    }
    fprintf(g, "EOD\n");
    const int driver = fv && s->series_resistance > 0.0 && r->dcapacitance_dx > 0.0;
    if (driver) {
        /* The driver-limited closed form of the electrical quasi-static limit, at the clamp's C':
         * F = F0 / (1 + R C' v)^2, i.e. v = (sqrt(F0 / F) - 1) / (R C'). */
        fprintf(g, "$c << EOD\n");
        for (int i = 1; i <= 100; ++i) {
            const double F = fmax * i / 100.0;
            const double v = (sqrt(fmax / F) - 1.0) / (s->series_resistance * r->dcapacitance_dx) / vmax;
            if (v <= 1.2) fprintf(g, "%.6g %.6g\n", v, F / fmax);
        }
        fprintf(g, "EOD\n");
    }
    if (fv) {
        fputs("set title ", g);
        hasel_plot_put_textf(g, "Force-velocity: quick release from %.3g %% strain (%s)", 100 * s->reference_strain,
                             s->name);
        fputs(" noenhanced\n", g);
        fprintf(g, "set xlabel 'velocity / largest shortening (%.4g m/s), negative: lengthening  [muscle: v / v_max]' noenhanced\n"
                   "set ylabel 'load / isometric force (%.4g N)  [muscle: F / F0]'\nset xzeroaxis\nset yrange [0:*]\n",
                vmax, fmax);
        fputs("plot $d u 1:2 w lp lw 2 pt 7 t 'fibre', $m u 1:2 w l lw 2 dt 2 t ", g);
        hasel_plot_put_textf(g, "Hill, %s (a = %.2g, b = %.2g)", mu->name, mu->hill_a, mu->hill_b);
        fputs(" noenhanced", g);
        if (driver) fputs(", $c u 1:2 w l lw 2 dt 3 t 'F0 / (1 + R dC/dx v)^2 (quasi-static)' noenhanced", g);
        fputs("\n", g);
    } else {
        fputs("set title ", g);
        hasel_plot_put_textf(g, "Force-length: static strain under isotonic loads (%s)", s->name);
        fputs(" noenhanced\n", g);
        fprintf(g, "set xlabel 'strain (%%)  [muscle: 100 (1 - L/L0)]'\nset ylabel 'load / largest (%.4g N)  [muscle: F / F(L0)]'\n", fmax);
        fputs("plot $d u 1:2 w lp lw 2 pt 7 t 'fibre', $m u 1:2 w l lw 2 dt 2 t ", g);
        hasel_plot_put_textf(g, "Ralston force-length, %s", mu->name);
        fputs(" noenhanced\n", g);
    }
    return hasel_plot_close(pl, err);
}

/* "; lens mode 101 Hz, damping 0.041" when the point has one, else "". */
static const char *lens_text(const hasel_sweep_point *p, char *buf, size_t size)
{
    if (!p->lens_found) return "";
    snprintf(buf, size, "; lens mode %.4g Hz, damping %.3g (estimate)", p->lens_frequency, p->lens_damping);
    return buf;
}

void hasel_report_sweep_text(FILE *fp, const hasel_scene *sc, const hasel_sweep_result *r, const char *dir)
{
    fprintf(fp, "scene %s: sweep of %zu values written to %s/sweep.csv\n", sc->name, r->n, dir);
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sweep_point *p = &r->points[i];
        char lens[96];
        if (sc->sweep_parameter == HASEL_SWEEP_NETLIST)
            fprintf(fp, "  %s = %-10.4g stroke %.3f %%, supply %.4g mJ, driver losses %.4g mJ, fibre losses %.4g mJ, "
                   "margins film %.3g liquid %.3g air %.3g, charge time %.4g ms\n",
                   sc->sweep_netlist_param, p->value, 100 * p->stroke, 1e3 * p->supply_J, 1e3 * p->driver_losses_J,
                   1e3 * p->fibre_losses_J, p->margin_film, p->margin_liquid, p->margin_air, 1e3 * p->charge_time);
        else if (sc->sweep_record == HASEL_RECORD_ACCURACY)
            fprintf(fp, "  %10.4g: strain error %.3g, force error %.3g (relative L2 against rtol 1e-11), %ld steps, %.4g s\n",
                   p->value, p->error_l2, p->error_force, p->steps, p->wall_s);
        else if (sc->sweep_record == HASEL_RECORD_RINGDOWN)
            if (p->ring_ok && p->ring_impacts == 0)
                fprintf(fp, "  %10.4g: damping ratio %.4g, frequency %.4g Hz (FFT), %.4g Hz (peaks)%s\n", p->value,
                       p->ring.damping_ratio, p->ring.frequency_fft, p->ring.frequency_peaks, lens_text(p, lens, sizeof lens));
            else if (p->ring_ok)
                fprintf(fp, "  %10.4g: decay by %ld impacts on a stop (no damping ratio): impact loss %.4g J, damping "
                       "loss %.4g J, log decrement %.4g, frequency %.4g Hz (FFT)\n",
                       p->value, p->ring_impacts, p->impact_loss, p->damping_loss, p->ring.log_decrement,
                       p->ring.frequency_fft);
            else
                fprintf(fp, "  %10.4g: %s\n", p->value,
                        p->ring.why[0] != '\0' ? p->ring.why : "no ring-down (the response does not oscillate during the hold)");
        else if (sc->sweep_record == HASEL_RECORD_SHORTENING_VELOCITY)
            fprintf(fp, "  %10.4g: load %.4g N, released from %.3g %% strain (isometric %.4g N): %s%.4g m/s at %.3g %% "
                   "strain\n",
                   p->value, p->load_force, 100 * sc->reference_strain, p->isometric_force,
                   p->reached ? "" : "(not measured) ", p->velocity, 100 * p->velocity_strain);
        else
            fprintf(fp, "  %10.4g: load %.4g N, static strain %.3f %%\n", p->value, p->load_force, 100 * p->static_strain);
    }
}
