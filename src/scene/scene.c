/* Scene files (see scene.h and docs/scenes.md): one key table read by inifile, then the design with
 * the scene's overrides, the defaults that depend on other keys, and the cross-key checks. */
#include "scene.h"

#include "../circuit/netlist.h"
#include "../effects/effect.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#define SCENE_KEYS_MAX 256
#define CAPACITANCE_NAMES_MAX 16
#define T_END_MARGIN 40e-3 /* s: t_end defaults to ramp + hold + fall + this (the ring-down) */
/* Upper ends of keys with no physical bound, far beyond any HASEL (docs/scenes.md "Ranges"): a
 * value past them is a typo, and integrating it only ends in a solver failure. */
#define T_MAX 1e5      /* s: ramp, hold, fall (a day) */
#define T_MIN 1e-12    /* s: a nonzero ramp, hold or fall shorter than this is refused (0 is a step) */
#define R_MAX 1e18     /* ohm (the effects' keys state their own ranges, effects/) */
#define FORCE_MAX 1e6  /* N: a load sweep's values, as [load] force (effects/load.c) */
#define MASS_MAX 1e4   /* kg: a mass sweep's values, as [load] mass (effects/inertia.c) */
#define SCALE_MAX 100  /* a size sweep's factor on every length of the design */

/* What the file is read into: the scene itself, and what needs work after reading (the design and
 * material paths, the fibre overrides, the capacitance index, the linear sweep). */
typedef struct scene_file {
    hasel_scene s;
    char design[HASEL_PATH_MAX], film[HASEL_PATH_MAX], liquid[HASEL_PATH_MAX];
    char muscle_reference[HASEL_PATH_MAX], compare_design[HASEL_PATH_MAX];
    double width, alpha0, thickness, voltage, pouch_length, electrode_length, electrode_clearance;
    double drive_voltage; /* [drive] voltage: it becomes the design's (the one voltage of the scene) */
    int capacitance;
    double from, to;
    int points;
    char sweep_parameter[80]; /* [sweep] parameter as written: a name of parameter_names or netlist:NAME */
    hasel_ini_key keys[SCENE_KEYS_MAX]; /* scene_keys, then the [optimize] keys */
    size_t nkeys;
    unsigned seen[SCENE_KEYS_MAX]; /* line of each key given, 0 if absent */
    const char *capacitance_names[CAPACITANCE_NAMES_MAX + 1];
    char include_path[256]; /* [drive] include_path as written */
    char points_text[4096]; /* [drive] points as written */
    double fr_from, fr_to;
    int fr_points;
} scene_file;

static const char *const analysis_names[] = {"curve",  "transient", "sweep", "severity", "muscle", "optimize",
                                             "frequency_response", NULL};
static const char *const drive_names[] = {"ideal", "netlist", NULL};
static const char *const precision_names[] = {"double", "single", "approx", NULL};
static const char *const parameter_names[] = {"load_force", "voltage", "mass", "scale", "rtol", "max_step", NULL};
static const char *const record_names[] = {"static_strain", "shortening_velocity", "ringdown", "accuracy", NULL};
static const char *const plots_names[] = {"none", "png", "svg", NULL};

#define FIELD(sec, key, kind_, field) \
    .section = sec, .name = key, .kind = kind_, .offset = offsetof(scene_file, field)
#define NUM(sec, key, field, lo_, open, hi_, hopen) \
    {FIELD(sec, key, HASEL_INI_NUMBER, field), .lo = lo_, .lo_open = open, .hi = hi_, .hi_open = hopen}
#define NONNEG(sec, key, field) NUM(sec, key, field, 0.0, 0, HUGE_VAL, 0)
#define INT(sec, key, field, lo_, hi_) {FIELD(sec, key, HASEL_INI_INTEGER, field), .lo = lo_, .hi = hi_}
#define CHOICE(sec, key, field, list) {FIELD(sec, key, HASEL_INI_CHOICE, field), .names = list}
#define SWITCH(sec, key, field) {FIELD(sec, key, HASEL_INI_SWITCH, field)}
#define TEXT(sec, key, kind_, field) {FIELD(sec, key, kind_, field), .size = sizeof(((scene_file *)0)->field)}

/* Ranges of the design keys as in modelfile.c: the model's validity, checked again as a whole. */
static const hasel_ini_key scene_keys[] = {
    TEXT("scene", "name", HASEL_INI_STRING, s.name),
    CHOICE("scene", "analysis", s.analysis, analysis_names),

    TEXT("fibre", "design", HASEL_INI_PATH, design),
    NUM("fibre", "width", width, 0.0, 1, 10.0, 0),
    NUM("fibre", "alpha0", alpha0, 0.0, 1, HASEL_PI_2, 1),
    NUM("fibre", "thickness", thickness, 1e-7, 0, 1e-2, 0),
    NUM("fibre", "voltage", voltage, 0.0, 0, 1e6, 0),
    NUM("fibre", "pouch_length", pouch_length, 0.0, 1, 10.0, 0),
    NUM("fibre", "electrode_length", electrode_length, 0.0, 1, 10.0, 0),
    NUM("fibre", "electrode_clearance", electrode_clearance, 0.0, 0, 1.0, 0),
    TEXT("fibre", "film", HASEL_INI_PATH, film),
    TEXT("fibre", "liquid", HASEL_INI_PATH, liquid),
    INT("fibre", "count", s.count, 1, 10000),
    NUM("fibre", "stray_capacitance", s.stray_capacitance, 0.0, 0, 1.0, 0),
    SWITCH("fibre", "pocket", s.pocket),

    CHOICE("drive", "kind", s.drive_kind, drive_names),
    NUM("drive", "voltage", drive_voltage, 0.0, 0, 1e6, 0),
    NUM("drive", "ramp", s.ramp, 0.0, 0, T_MAX, 0),
    NUM("drive", "hold", s.hold, 0.0, 0, T_MAX, 0),
    NUM("drive", "fall", s.fall, 0.0, 0, T_MAX, 0),
    NUM("drive", "series_resistance", s.series_resistance, 0.0, 0, R_MAX, 0),
    TEXT("drive", "netlist", HASEL_INI_PATH, s.netlist),
    TEXT("drive", "parameters", HASEL_INI_STRING, s.netlist_params),
    TEXT("drive", "include_path", HASEL_INI_STRING, include_path),
    CHOICE("drive", "waveform", s.waveform, hasel_waveform_names),
    NUM("drive", "frequency", s.frequency, 0.0, 1, 1e9, 0),
    NUM("drive", "amplitude", s.amplitude, 0.0, 0, 1e6, 0),
    NUM("drive", "offset", s.offset, -1e6, 0, 1e6, 0),
    NUM("drive", "duty", s.duty, 0.0, 1, 1.0, 1),
    TEXT("drive", "points", HASEL_INI_STRING, points_text),
    TEXT("drive", "file", HASEL_INI_PATH, s.drive_file),

    /* [load] and the effects' own [effects] keys come from their key tables (effects/effect.h),
     * appended at load; the capacitance model and its precision are not effects. */
    CHOICE("effects", "capacitance", capacitance, NULL), /* names filled in from hasel_capacitance_types */
    CHOICE("effects", "elliptic_precision", s.precision, precision_names),

    TEXT("sweep", "parameter", HASEL_INI_STRING, sweep_parameter),
    {FIELD("sweep", "values", HASEL_INI_LIST, s.sweep_values), .size = sizeof(((hasel_scene *)0)->sweep_values),
     .count_offset = offsetof(scene_file, s.sweep_count), .lo = 0.0, .hi = HUGE_VAL},
    NONNEG("sweep", "from", from),
    NONNEG("sweep", "to", to),
    INT("sweep", "count", points, 2, HASEL_SWEEP_MAX),
    CHOICE("sweep", "record", s.sweep_record, record_names),
    NUM("sweep", "reference_strain", s.reference_strain, 0.0, 1, 1.0, 1),

    NUM("severity", "required_strain", s.required_strain, 0.0, 0, 1.0, 1),
    NUM("severity", "safety_factor", s.safety_factor, 1.0, 0, 100.0, 0),
    NUM("severity", "max_strain_loss", s.max_strain_loss, 0.0, 1, 1.0, 0),

    INT("muscle", "fibres", s.muscle_fibres, 1, 10000),
    INT("muscle", "pouches", s.muscle_pouches, 1, 1000),
    INT("muscle", "seed", s.muscle_seed, 0, 2147483647.0),
    NUM("muscle", "thickness_spread", s.thickness_spread, 0.0, 0, 0.3, 0),
    NUM("muscle", "alpha0_spread", s.alpha0_spread, 0.0, 0, 0.3, 0),
    NUM("muscle", "width_spread", s.width_spread, 0.0, 0, 0.3, 0),
    NUM("muscle", "circuit_time", s.circuit_time, 0.0, 0, 1e5, 0),
    TEXT("muscle", "reference", HASEL_INI_PATH, muscle_reference),
    TEXT("muscle", "compare_design", HASEL_INI_PATH, compare_design),

    NUM("solver", "rtol", s.rtol, 1e-14, 0, 1e-1, 0),
    NUM("solver", "atol", s.atol, 1e-15, 0, 1e-3, 0),
    NUM("solver", "max_step", s.max_step, 0.0, 0, 1e6, 0),
    NUM("solver", "coupling_tol", s.coupling_tol, 0.0, 1, 0.1, 0),
    NUM("solver", "voltage_step", s.voltage_step, 0.0, 0, 1e6, 0),
    TEXT("solver", "spice_options", HASEL_INI_STRING, s.spice_options),
    NUM("solver", "t_end", s.t_end, 1e-9, 0, 1e6, 0),
    NUM("solver", "wall_limit", s.wall_limit, 1e-3, 0, 1e7, 0),
    NUM("solver", "memory_limit", s.memory_limit, 1e7, 0, 1e13, 0),
    NUM("solver", "node_limit", s.node_limit, 1.0, 0, 1e12, 0),

    {FIELD("frequency_response", "frequencies", HASEL_INI_LIST, s.fr_frequencies),
     .size = sizeof(((hasel_scene *)0)->fr_frequencies), .count_offset = offsetof(scene_file, s.fr_count), .lo = 0.0,
     .lo_open = 1, .hi = 1e6},
    NUM("frequency_response", "from", fr_from, 0.0, 1, 1e6, 0),
    NUM("frequency_response", "to", fr_to, 0.0, 1, 1e6, 0),
    INT("frequency_response", "count", fr_points, 2, HASEL_SWEEP_MAX),
    NUM("frequency_response", "tolerance", s.fr_tolerance, 0.0, 1, 0.1, 0),
    INT("frequency_response", "max_periods", s.fr_max_periods, 3, 100000),

    TEXT("output", "dir", HASEL_INI_PATH, s.output_dir),
    CHOICE("output", "plots", s.plots, plots_names),
    SWITCH("output", "raw", s.raw),
    NUM("output", "csv_interval", s.csv_interval, 0.0, 0, 1e6, 0),
};
#define NKEYS (sizeof scene_keys / sizeof scene_keys[0])
_Static_assert(NKEYS <= SCENE_KEYS_MAX, "raise SCENE_KEYS_MAX");

/* The line of a key in the file (the scene's keys and the effects'), 0 if it was not given. */
static unsigned given(const scene_file *f, const char *section, const char *name)
{
    for (size_t i = 0; i < f->nkeys; ++i)
        if (strcmp(f->keys[i].section, section) == 0 && strcmp(f->keys[i].name, name) == 0) return f->seen[i];
    return 0;
}

/* "path:line" of the key at fault (of the first of the keys given, in order), or "path". */
typedef struct { char text[HASEL_PATH_MAX + 16]; } where_t;

static where_t at(const scene_file *f, const char *path, const char *section, const char *name, const char *section2,
                  const char *name2)
{
    where_t w;
    unsigned line = given(f, section, name);
    if (line == 0 && section2 != NULL) line = given(f, section2, name2);
    if (line > 0) snprintf(w.text, sizeof w.text, "%s:%u", path, line);
    else snprintf(w.text, sizeof w.text, "%s", path);
    return w;
}

/* The built-in design: the paper's optimum with the materials of models/materials/bopp.ini and
 * fr3.ini (test_scene checks that it equals models/designs/paper-optimum.ini). */
static void default_design(hasel_design *d)
{
    memset(d, 0, sizeof *d);
    snprintf(d->name, sizeof d->name, "paper optimum (Liu et al. 2023)");
    d->fibre = hasel_fibre_default();
    snprintf(d->film.name, sizeof d->film.name, "BOPP");
    snprintf(d->film.role, sizeof d->film.role, "film");
    d->film.relative_permittivity = 2.2;
    d->film.youngs_modulus = 2.5e9;
    d->film.poisson_ratio = 0.33;
    d->film.density = 910.0;
    d->film.tensile_strength = 150e6;
    d->film.breakdown_field = 450e6;
    snprintf(d->liquid.name, sizeof d->liquid.name, "FR3 natural ester oil");
    snprintf(d->liquid.role, sizeof d->liquid.role, "liquid");
    d->liquid.relative_permittivity = 3.2;
    d->liquid.density = 960.0;
    d->liquid.viscosity = 0.06;
    d->liquid.breakdown_field = 28e6;
    snprintf(d->outer.name, sizeof d->outer.name, "air");
    snprintf(d->outer.role, sizeof d->outer.role, "outer");
    d->outer.relative_permittivity = 1.0;
    snprintf(d->electrode.name, sizeof d->electrode.name, "hydrogel");
    snprintf(d->electrode.role, sizeof d->electrode.role, "electrode");
    d->electrode.relative_permittivity = 80.0;
    d->electrode.youngs_modulus = 300e3;
    d->electrode.poisson_ratio = 0.49;
    d->electrode.density = 1270.0;
    d->electrode.strain_limit = 0.2;
    d->seal_strength_min = 150.0;
    d->seal_strength_max = 750.0;
}

void hasel_scene_validation_design(hasel_design *d)
{
    default_design(d);
    memset(d->name, 0, sizeof d->name); /* whole-struct comparisons see every byte */
    snprintf(d->name, sizeof d->name, "paper FE validation geometry");
    d->fibre.width = 120e-3;
    d->fibre.alpha0 = 0.2415;
    d->fibre.thickness = 18e-6;
    d->fibre.voltage = 8000.0;
}

void hasel_scene_defaults(hasel_scene *s)
{
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "default");
    s->analysis = HASEL_ANALYSIS_TRANSIENT;
    default_design(&s->design);
    s->count = 1;
    s->drive_kind = HASEL_DRIVE_IDEAL;
    s->ramp = 40e-3;
    s->hold = 60e-3;
    s->fall = 40e-3;
    s->capacitance = &hasel_capacitance_elliptic;
    s->precision = HASEL_PREC_DOUBLE;
    hasel_effect_scene_defaults(s); /* inertia and viscous on: the transient needs them */
    s->sweep_parameter = HASEL_SWEEP_LOAD_FORCE;
    s->sweep_record = HASEL_RECORD_STATIC_STRAIN;
    s->reference_strain = 0.05;
    s->duty = 0.5;
    s->fr_tolerance = 1e-4;
    s->fr_max_periods = 400;
    s->required_strain = 0.05;
    s->safety_factor = 1.5;
    s->max_strain_loss = 0.1;
    s->muscle_fibres = 80;
    s->muscle_pouches = 10;
    s->muscle_seed = 1;
    s->muscle_reference = hasel_muscle_default();
    hasel_scene_validation_design(&s->compare_design);
    s->rtol = 1e-6;
    s->atol = 1e-9;
    s->max_step = 0.0;
    s->coupling_tol = 1e-3;
    s->wall_limit = 600.0;
    s->memory_limit = 4e9;
    s->node_limit = 1e6;
    s->t_end = s->ramp + s->hold + s->fall + T_END_MARGIN;
    snprintf(s->output_dir, sizeof s->output_dir, "out/%s", s->name);
    s->plots = HASEL_PLOTS_PNG;
    s->raw = 1;
    hasel_optimize_config_defaults(&s->optimize);
}

int hasel_scene_name_check(const char *name, hasel_error *err)
{
    const size_t n = strlen(name);
    if (n == 0) return hasel_error_set(err, HASEL_EINVAL, "is empty");
    if (n > HASEL_SCENE_NAME_MAX)
        return hasel_error_set(err, HASEL_EINVAL, "'%.20s...' is longer than %d bytes", name, HASEL_SCENE_NAME_MAX);
    /* It becomes a folder name (out/<name>) and a title: one plain name, nothing a path or a
     * terminal would read as more. */
    if (name[0] == '.' || strchr(name, '/') != NULL || strstr(name, "..") != NULL)
        return hasel_error_set(err, HASEL_EINVAL, "'%s' is not a plain name (no '/', no '..', no leading '.')", name);
    const size_t bad = hasel_utf8_first_unprintable(name, n);
    if (bad < n)
        return hasel_error_set(err, HASEL_EINVAL, "has a byte 0x%02x that is not printable UTF-8 at byte %zu",
                               (unsigned char)name[bad], bad + 1);
    return HASEL_OK;
}

/* The file name without its folder and a trailing ".ini". */
static int default_name(const char *path, char *out, size_t size, hasel_error *err)
{
    const char *base = strrchr(path, '/');
    base = base != NULL ? base + 1 : path;
    size_t n = strlen(base);
    if (n > 4 && strcmp(base + n - 4, ".ini") == 0) n -= 4;
    if (n == 0) return hasel_error_set(err, HASEL_EINVAL, "%s: no file name to name the scene by: give [scene] name", path);
    if (n >= size)
        return hasel_error_set(err, HASEL_EINVAL, "%s: the file name is longer than %zu characters: give [scene] name",
                               path, size - 1);
    memcpy(out, base, n);
    out[n] = '\0';
    return HASEL_OK;
}

static int load_material(const char *scene_path, const char *path, const char *role, hasel_material *m,
                         hasel_error *err)
{
    hasel_material tmp;
    int s = hasel_material_load(path, &tmp, err);
    if (s != HASEL_OK) {
        hasel_error_prefix(err, "%s: [fibre] %s", scene_path, role);
        return s;
    }
    if (strcmp(tmp.role, role) != 0)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [fibre] %s = '%s' has role '%s' where a %s is needed",
                               scene_path, role, path, tmp.role, role);
    *m = tmp;
    return HASEL_OK;
}

/* [fibre]: the design file (or the built-in one), its materials replaced, its numbers overridden. */
static int build_design(scene_file *f, const char *path, hasel_error *err)
{
    hasel_design *d = &f->s.design;
    int s = HASEL_OK;
    if (given(f, "fibre", "design")) {
        s = hasel_design_load(f->design, d, err);
        if (s != HASEL_OK) {
            hasel_error_prefix(err, "%s: [fibre] design", path);
            return s;
        }
    }
    hasel_fibre *fb = &d->fibre;
    if (given(f, "fibre", "film")) {
        if ((s = load_material(path, f->film, "film", &d->film, err))) return s;
        fb->eps_film = d->film.relative_permittivity;
        fb->film_breakdown_field = d->film.breakdown_field;
    }
    if (given(f, "fibre", "liquid")) {
        if ((s = load_material(path, f->liquid, "liquid", &d->liquid, err))) return s;
        fb->eps_liquid = d->liquid.relative_permittivity;
        fb->liquid_breakdown_field = d->liquid.breakdown_field;
    }
    if (given(f, "fibre", "width")) fb->width = f->width;
    if (given(f, "fibre", "alpha0")) fb->alpha0 = f->alpha0;
    if (given(f, "fibre", "thickness")) fb->thickness = f->thickness;
    if (given(f, "fibre", "voltage")) fb->voltage = f->voltage;
    if (given(f, "fibre", "pouch_length")) fb->pouch_length = f->pouch_length;
    if (given(f, "fibre", "electrode_length")) fb->electrode_length = f->electrode_length;
    if (given(f, "fibre", "electrode_clearance")) fb->electrode_clearance = f->electrode_clearance;
    s = hasel_fibre_check(fb, err);
    if (s != HASEL_OK) hasel_error_prefix(err, "%s: [fibre]", path);
    return s;
}

/* Keys of one drive kind have no effect with the other: refused, saying where the value belongs. */
static int drive_keys_used(const scene_file *f, const char *path, hasel_error *err)
{
    const hasel_scene *s = &f->s;
    const int netlist = s->drive_kind == HASEL_DRIVE_NETLIST;
    static const struct {
        const char *section, *name;
        int netlist;  /* the key belongs to this drive: 1 netlist, 0 ideal */
        int analyses; /* bit per enum hasel_analysis where the key is used with the OTHER drive too */
        const char *instead;
    } keys[] = {
        {"drive", "ramp", 0, 1 << HASEL_ANALYSIS_SEVERITY, "the netlist's sources set the timing (a PWL or PULSE source)"},
        {"drive", "hold", 0, 1 << HASEL_ANALYSIS_SEVERITY, "the netlist's sources set the timing (a PWL or PULSE source)"},
        {"drive", "fall", 0, 0, "the netlist's sources set the timing (a PWL or PULSE source)"},
        {"drive", "voltage", 0, ~((1 << HASEL_ANALYSIS_TRANSIENT) | (1 << HASEL_ANALYSIS_SWEEP)),
         "the netlist's sources set the voltage (or a .param of the netlist: [drive] parameters)"},
        {"fibre", "stray_capacitance", 0, 0,
         "put a capacitor across the fibre's nodes in the netlist (C_stray fp 0 1p)"},
        {"solver", "coupling_tol", 1, 0, "the ideal drive has no circuit to couple"},
        {"solver", "voltage_step", 1, 0, "the ideal drive has no circuit steps"},
        {"output", "raw", 1, 0, "the ideal drive has no circuit waveforms"},
        {"output", "csv_interval", 1, 0, "the ideal drive writes timeseries.csv on its fixed grid"},
    };
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; ++i) {
        if (keys[i].netlist == netlist || !given(f, keys[i].section, keys[i].name)) continue;
        if (keys[i].analyses & (1 << s->analysis)) continue;
        return hasel_error_set(err, HASEL_EINVAL, "%s: [%s] %s has no effect with [drive] kind = %s: %s",
                               at(f, path, keys[i].section, keys[i].name, NULL, NULL).text, keys[i].section,
                               keys[i].name, netlist ? "netlist" : "ideal", keys[i].instead);
    }
    return HASEL_OK;
}

static int check_drive(const scene_file *f, const char *path, hasel_error *err)
{
    const hasel_scene *s = &f->s;
    if (s->drive_kind == HASEL_DRIVE_IDEAL && given(f, "drive", "netlist"))
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] netlist is given but [drive] kind = ideal",
                               at(f, path, "drive", "netlist", NULL, NULL).text);
    if (s->drive_kind == HASEL_DRIVE_NETLIST && !given(f, "drive", "netlist"))
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] kind = netlist needs [drive] netlist",
                               at(f, path, "drive", "kind", NULL, NULL).text);
    if (s->drive_kind == HASEL_DRIVE_NETLIST && s->analysis == HASEL_ANALYSIS_SWEEP &&
        s->sweep_parameter != HASEL_SWEEP_NETLIST)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [sweep] parameter = %s with [drive] kind = netlist: a netlist drive sweeps its own "
                               "parameters (parameter = netlist:NAME, a .param of the netlist)",
                               at(f, path, "sweep", "parameter", "drive", "kind").text, f->sweep_parameter);
    if (s->drive_kind != HASEL_DRIVE_NETLIST && s->analysis == HASEL_ANALYSIS_SWEEP &&
        s->sweep_parameter == HASEL_SWEEP_NETLIST)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [sweep] parameter = %s needs [drive] kind = netlist",
                               at(f, path, "sweep", "parameter", NULL, NULL).text, f->sweep_parameter);
    int st = drive_keys_used(f, path, err);
    if (st != HASEL_OK) return st;
    if (given(f, "output", "raw") && s->analysis != HASEL_ANALYSIS_TRANSIENT)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [output] raw has no effect with analysis = %s (only a transient "
                               "writes circuit.raw)",
                               at(f, path, "output", "raw", NULL, NULL).text, analysis_names[s->analysis]);
    if (given(f, "output", "csv_interval") && s->analysis != HASEL_ANALYSIS_TRANSIENT && s->analysis != HASEL_ANALYSIS_MUSCLE)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [output] csv_interval has no effect with analysis = %s (it thins "
                               "circuit.csv and fibre-*.csv of a transient or a muscle)",
                               at(f, path, "output", "csv_interval", NULL, NULL).text, analysis_names[s->analysis]);
    if (given(f, "drive", "parameters")) {
        if (s->drive_kind != HASEL_DRIVE_NETLIST)
            return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] parameters is for kind = netlist",
                                   at(f, path, "drive", "parameters", NULL, NULL).text);
        st = hasel_netlist_params_check(s->netlist_params, err);
        if (st != HASEL_OK) {
            hasel_error_prefix(err, "%s: [drive] parameters", at(f, path, "drive", "parameters", NULL, NULL).text);
            return st;
        }
    }
    static const char *const child_keys[] = {"memory_limit", "node_limit"};
    for (size_t k = 0; k < sizeof child_keys / sizeof child_keys[0]; ++k)
        if (given(f, "solver", child_keys[k]) && s->drive_kind != HASEL_DRIVE_NETLIST)
            return hasel_error_set(err, HASEL_EINVAL,
                                   "%s: [solver] %s bounds the confined ngspice child: it is for [drive] kind = netlist",
                                   at(f, path, "solver", child_keys[k], NULL, NULL).text, child_keys[k]);
    if (given(f, "solver", "spice_options")) {
        if (s->drive_kind != HASEL_DRIVE_NETLIST)
            return hasel_error_set(err, HASEL_EINVAL, "%s: [solver] spice_options is for [drive] kind = netlist",
                                   at(f, path, "solver", "spice_options", NULL, NULL).text);
        char card[HASEL_NETLIST_OPTIONS_LINE];
        st = hasel_netlist_options_card(s->spice_options, card, sizeof card, err);
        if (st != HASEL_OK) {
            hasel_error_prefix(err, "%s: [solver] spice_options", at(f, path, "solver", "spice_options", NULL, NULL).text);
            return st;
        }
    }
    if (s->drive_kind == HASEL_DRIVE_NETLIST && s->series_resistance > 0.0)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [drive] series_resistance is for kind = ideal; with a netlist put it in the circuit",
                               at(f, path, "drive", "series_resistance", NULL, NULL).text);
    return HASEL_OK;
}

/* [drive] include_path: each folder, relative to the scene file, must exist (the netlist policy
 * allows includes from it as from the netlist's own folder). */
static int resolve_include_path(scene_file *f, const char *path, hasel_error *err)
{
    hasel_scene *s = &f->s;
    s->include_path_count = 0;
    if (!given(f, "drive", "include_path")) return HASEL_OK;
    const char *where = at(f, path, "drive", "include_path", NULL, NULL).text;
    if (s->drive_kind != HASEL_DRIVE_NETLIST)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] include_path is for kind = netlist", where);
    char dir[HASEL_PATH_MAX];
    hasel_ini_dirname(path, dir, sizeof dir);
    for (const char *p = f->include_path; *p != '\0';) {
        size_t n = strcspn(p, ",");
        const char *a = p, *b = p + n;
        while (a < b && isspace((unsigned char)*a)) ++a;
        while (b > a && isspace((unsigned char)b[-1])) --b;
        p += n + (p[n] == ',');
        if (a == b) return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] include_path: an empty folder name", where);
        if (s->include_path_count == HASEL_SCENE_INCLUDE_MAX)
            return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] include_path: more than %d folders", where,
                                   HASEL_SCENE_INCLUDE_MAX);
        char name[HASEL_PATH_MAX];
        snprintf(name, sizeof name, "%.*s", (int)(b - a), a);
        char *out = s->include_path[s->include_path_count];
        if (hasel_ini_resolve(dir, name, out, HASEL_PATH_MAX, err) != HASEL_OK) {
            hasel_error_prefix(err, "%s: [drive] include_path", where);
            return HASEL_EINVAL;
        }
        struct stat st;
        if (stat(out, &st) != 0)
            return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] include_path: '%s': %s", where, name, strerror(errno));
        if (!S_ISDIR(st.st_mode))
            return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] include_path: '%s' is not a folder", where, name);
        s->include_path_count++;
    }
    return HASEL_OK;
}

/* [drive] waveform: each waveform's own keys and no other's; the points of pwl and file read. */
static int check_waveform(scene_file *f, const char *path, hasel_error *err)
{
    hasel_scene *s = &f->s;
    static const struct { const char *key, *owner; unsigned waveforms; } keys[] = {
        {"voltage", "ramp", 1u << HASEL_WAVE_RAMP},
        {"ramp", "ramp", 1u << HASEL_WAVE_RAMP},
        {"hold", "ramp", 1u << HASEL_WAVE_RAMP},
        {"fall", "ramp", 1u << HASEL_WAVE_RAMP},
        {"frequency", "sine or square", 1u << HASEL_WAVE_SINE | 1u << HASEL_WAVE_SQUARE},
        {"amplitude", "sine or square", 1u << HASEL_WAVE_SINE | 1u << HASEL_WAVE_SQUARE},
        {"offset", "sine or square", 1u << HASEL_WAVE_SINE | 1u << HASEL_WAVE_SQUARE},
        {"duty", "square", 1u << HASEL_WAVE_SQUARE},
        {"points", "pwl", 1u << HASEL_WAVE_PWL},
        {"file", "file", 1u << HASEL_WAVE_FILE},
    };
    const int fr = s->analysis == HASEL_ANALYSIS_FREQUENCY_RESPONSE;
    if (s->drive_kind == HASEL_DRIVE_NETLIST) {
        for (size_t i = 0; i < sizeof keys / sizeof keys[0]; ++i)
            if (i >= 4 && given(f, "drive", keys[i].key))
                return hasel_error_set(err, HASEL_EINVAL,
                                       "%s: [drive] %s is for kind = ideal (with a netlist the circuit makes the waveform)",
                                       at(f, path, "drive", keys[i].key, NULL, NULL).text, keys[i].key);
        if (given(f, "drive", "waveform"))
            return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] waveform is for kind = ideal",
                                   at(f, path, "drive", "waveform", NULL, NULL).text);
        if (fr)
            return hasel_error_set(err, HASEL_EINVAL, "%s: analysis = frequency_response drives the ideal source (kind = ideal)",
                                   at(f, path, "drive", "kind", NULL, NULL).text);
        return HASEL_OK;
    }
    if (fr && !given(f, "drive", "waveform")) s->waveform = HASEL_WAVE_SINE;
    const char *wave = hasel_waveform_names[s->waveform];
    if (fr && s->waveform != HASEL_WAVE_SINE)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] waveform = %s: analysis = frequency_response drives a sine",
                               at(f, path, "drive", "waveform", NULL, NULL).text, wave);
    if (s->waveform != HASEL_WAVE_RAMP && s->analysis != HASEL_ANALYSIS_TRANSIENT && !fr)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] waveform = %s is for analysis = transient (this is %s)",
                               at(f, path, "drive", "waveform", NULL, NULL).text, wave, analysis_names[s->analysis]);
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; ++i)
        if (given(f, "drive", keys[i].key) && !(keys[i].waveforms & 1u << s->waveform))
            return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] %s is for waveform = %s (this scene's waveform is %s)",
                                   at(f, path, "drive", keys[i].key, NULL, NULL).text, keys[i].key, keys[i].owner, wave);
    if (fr && given(f, "drive", "frequency"))
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [drive] frequency: analysis = frequency_response sets it from [frequency_response] "
                               "frequencies (or from, to, count)",
                               at(f, path, "drive", "frequency", NULL, NULL).text);
    const char *need = NULL;
    if ((s->waveform == HASEL_WAVE_SINE || s->waveform == HASEL_WAVE_SQUARE) && !fr && !given(f, "drive", "frequency"))
        need = "frequency";
    else if ((s->waveform == HASEL_WAVE_SINE || s->waveform == HASEL_WAVE_SQUARE) && !given(f, "drive", "amplitude"))
        need = "amplitude";
    else if (fr && !given(f, "drive", "offset")) need = "offset";
    else if (s->waveform == HASEL_WAVE_PWL && !given(f, "drive", "points")) need = "points";
    else if (s->waveform == HASEL_WAVE_FILE && !given(f, "drive", "file")) need = "file";
    if (need != NULL)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] waveform = %s needs [drive] %s%s",
                               at(f, path, "drive", "waveform", "scene", "analysis").text, wave, need,
                               fr ? " (the operating point and the swing of the frequency response)" : "");
    if (fr && (s->offset == 0.0 || !(s->amplitude > 0.0)))
        return hasel_error_set(err, HASEL_ERANGE,
                               "%s: [drive] offset = %g V, amplitude = %g V: a frequency response needs an amplitude > 0 "
                               "and an offset != 0 (the force goes with V^2: about 0 V the response is all at twice "
                               "the drive frequency)",
                               at(f, path, "drive", "offset", "drive", "amplitude").text, s->offset, s->amplitude);
    hasel_error local = {0};
    if (s->waveform == HASEL_WAVE_PWL &&
        hasel_drive_parse_points(f->points_text, s->drive_points, HASEL_DRIVE_POINTS_MAX, &s->drive_npoints, &local) != HASEL_OK)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] points: %s", at(f, path, "drive", "points", NULL, NULL).text,
                               local.message);
    if (s->waveform == HASEL_WAVE_FILE &&
        hasel_drive_read_csv(s->drive_file, s->drive_points, HASEL_DRIVE_POINTS_MAX, &s->drive_npoints, &local) != HASEL_OK)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] file: %s", at(f, path, "drive", "file", NULL, NULL).text,
                               local.message);
    return HASEL_OK;
}

/* [frequency_response]: the frequencies, a list or a log range, increasing. */
static int check_frequency_response(scene_file *f, const char *path, hasel_error *err)
{
    hasel_scene *s = &f->s;
    if (s->analysis != HASEL_ANALYSIS_FREQUENCY_RESPONSE) return HASEL_OK;
    if (given(f, "solver", "t_end"))
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [solver] t_end: a frequency response runs each frequency until it is steady "
                               "([frequency_response] tolerance, max_periods)",
                               at(f, path, "solver", "t_end", NULL, NULL).text);
    if (hasel_effect_switch_on(s, "breakdown"))
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [effects] breakdown: a frequency response reports no breakdown margins (run the "
                               "sine as analysis = transient)",
                               at(f, path, "effects", "breakdown", NULL, NULL).text);
    static const char *const range[] = {"from", "to", "count"};
    int nrange = 0;
    for (size_t i = 0; i < 3; ++i) nrange += given(f, "frequency_response", range[i]) != 0;
    const char *where = at(f, path, "frequency_response", "frequencies", "frequency_response", "from").text;
    if (given(f, "frequency_response", "frequencies") && nrange > 0)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [frequency_response] give either frequencies or from, to and count, not both", where);
    if (!given(f, "frequency_response", "frequencies") && nrange < 3)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: analysis = frequency_response needs [frequency_response] frequencies (or from, to "
                               "and count, log spaced)",
                               at(f, path, "frequency_response", "from", "scene", "analysis").text);
    if (nrange == 3) {
        const size_t n = (size_t)f->fr_points;
        for (size_t k = 0; k < n; ++k)
            s->fr_frequencies[k] = f->fr_from * pow(f->fr_to / f->fr_from, (double)k / (double)(n - 1));
        s->fr_frequencies[n - 1] = f->fr_to;
        s->fr_count = n;
    }
    for (size_t k = 1; k < s->fr_count; ++k)
        if (!(s->fr_frequencies[k] > s->fr_frequencies[k - 1]))
            return hasel_error_set(err, HASEL_ERANGE, "%s: [frequency_response] frequency %zu = %g Hz: the frequencies must "
                                   "increase", where, k + 1, s->fr_frequencies[k]);
    return HASEL_OK;
}

static int check_effects(const scene_file *f, const char *path, hasel_error *err)
{
    const hasel_scene *s = &f->s;
    /* An effect's key given while its switch is off would have no effect: refused. */
    for (size_t i = 0; i < f->nkeys; ++i) {
        const char *req = f->seen[i] ? hasel_effect_key_requires(f->keys[i].section, f->keys[i].name) : NULL;
        if (req != NULL && !hasel_effect_switch_on(s, req))
            return hasel_error_set(err, HASEL_EINVAL, "%s:%u: [%s] %s is given but [effects] %s is off", path, f->seen[i],
                                   f->keys[i].section, f->keys[i].name, req);
    }
    const int inertia = hasel_effect_switch_on(s, "inertia");
    const int dissipates = hasel_effect_switch_on(s, "viscous") || hasel_effect_switch_on(s, "rayleigh") ||
                           hasel_effect_value(s, "load", "damping") > 0.0;
    if (s->analysis != HASEL_ANALYSIS_CURVE && !inertia && !dissipates)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [scene] analysis = %s: transient needs inertia or a dissipative effect "
                               "([effects] inertia, viscous or rayleigh on, or [load] damping > 0)",
                               at(f, path, "effects", "inertia", "scene", "analysis").text, analysis_names[s->analysis]);
    /* The fibre's own mass is liquid plus films (effects/inertia.c): zero only if neither has a density.
     * A mass sweep replaces [load] mass by each of its values. */
    double load_mass = hasel_effect_value(s, "load", "mass");
    if (s->analysis == HASEL_ANALYSIS_SWEEP && s->sweep_parameter == HASEL_SWEEP_MASS)
        for (size_t k = 0; k < s->sweep_count; ++k) load_mass = k == 0 ? s->sweep_values[0] : fmin(load_mass, s->sweep_values[k]);
    if (inertia && !(load_mass > 0.0) && !(s->design.film.density > 0.0) && !(s->design.liquid.density > 0.0))
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [effects] inertia is on but the moving mass is zero: [load] mass = 0 and "
                               "neither the film '%s' nor the liquid '%s' has a density",
                               at(f, path, "effects", "inertia", "load", "mass").text, s->design.film.name,
                               s->design.liquid.name);
    return HASEL_OK;
}

static int check_sweep(scene_file *f, const char *path, hasel_error *err)
{
    hasel_scene *s = &f->s;
    static const char *const keys[] = {"parameter", "values", "from", "to", "count", "record", "reference_strain"};
    if (s->analysis != HASEL_ANALYSIS_SWEEP) {
        for (size_t i = 0; i < sizeof keys / sizeof keys[0]; ++i)
            if (given(f, "sweep", keys[i]))
                return hasel_error_set(err, HASEL_EINVAL,
                                       "%s: [sweep] %s is given but [scene] analysis = %s (a sweep needs analysis = sweep)",
                                       at(f, path, "sweep", keys[i], NULL, NULL).text, keys[i], analysis_names[s->analysis]);
        return HASEL_OK;
    }
    if (!given(f, "sweep", "parameter"))
        return hasel_error_set(err, HASEL_EINVAL, "%s: [scene] analysis = sweep needs [sweep] parameter",
                               at(f, path, "scene", "analysis", NULL, NULL).text);
    static const char *const linear[] = {"from", "to", "count"};
    int nlinear = 0;
    for (size_t i = 0; i < 3; ++i) nlinear += given(f, "sweep", linear[i]);
    if (given(f, "sweep", "values") && nlinear > 0) {
        size_t i = 0;
        while (!given(f, "sweep", linear[i])) ++i;
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [sweep] values and [sweep] %s are both given: give either values or from, to and count",
                               at(f, path, "sweep", linear[i], NULL, NULL).text, linear[i]);
    }
    if (!given(f, "sweep", "values") && nlinear == 0)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [scene] analysis = sweep needs [sweep] values (or [sweep] from, to and count)",
                               at(f, path, "scene", "analysis", NULL, NULL).text);
    if (nlinear > 0) {
        for (size_t i = 0; i < 3; ++i)
            if (!given(f, "sweep", linear[i]))
                return hasel_error_set(err, HASEL_EINVAL,
                                       "%s: [sweep] from, to and count go together: [sweep] %s is missing",
                                       at(f, path, "sweep", "from", "sweep", "to").text, linear[i]);
        /* value k = from + k (to - from) / (count - 1); the last is `to` exactly. */
        size_t n = (size_t)f->points;
        for (size_t k = 0; k + 1 < n; ++k) s->sweep_values[k] = f->from + (double)k * (f->to - f->from) / (double)(n - 1);
        s->sweep_values[n - 1] = f->to;
        s->sweep_count = n;
    }
    for (size_t k = 0; k < s->sweep_count; ++k) {
        double x = s->sweep_values[k];
        if (s->sweep_parameter == HASEL_SWEEP_SCALE && !(x > 0.0 && x <= SCALE_MAX))
            return hasel_error_set(err, HASEL_ERANGE, "%s: [sweep] value %zu = %g: parameter = scale needs values > 0 and <= 100",
                                   at(f, path, "sweep", "values", "sweep", "from").text, k + 1, x);
        if ((s->sweep_parameter == HASEL_SWEEP_LOAD_FORCE && !(x <= FORCE_MAX)) ||
            (s->sweep_parameter == HASEL_SWEEP_MASS && !(x <= MASS_MAX)))
            return hasel_error_set(err, HASEL_ERANGE, "%s: [sweep] value %zu = %g: parameter = %s needs values <= %g",
                                   at(f, path, "sweep", "values", "sweep", "from").text, k + 1, x,
                                   parameter_names[s->sweep_parameter],
                                   s->sweep_parameter == HASEL_SWEEP_MASS ? MASS_MAX : FORCE_MAX);
        if (s->sweep_parameter == HASEL_SWEEP_RTOL && !(x >= 1e-14 && x <= 0.1))
            return hasel_error_set(err, HASEL_ERANGE, "%s: [sweep] value %zu = %g: parameter = rtol needs values in [1e-14, 0.1]",
                                   at(f, path, "sweep", "values", "sweep", "from").text, k + 1, x);
        if (s->sweep_parameter == HASEL_SWEEP_MAX_STEP && !(x <= 1e6))
            return hasel_error_set(err, HASEL_ERANGE, "%s: [sweep] value %zu = %g: parameter = max_step needs values <= 1e+06 s",
                                   at(f, path, "sweep", "values", "sweep", "from").text, k + 1, x);
        if (s->sweep_parameter == HASEL_SWEEP_VOLTAGE && !(x <= 1e6))
            return hasel_error_set(err, HASEL_ERANGE, "%s: [sweep] value %zu = %g: parameter = voltage needs values <= 1e+06",
                                   at(f, path, "sweep", "values", "sweep", "from").text, k + 1, x);
    }
    if (s->sweep_parameter == HASEL_SWEEP_NETLIST) {
        static const char *const fixed[] = {"record", "reference_strain"};
        for (size_t i = 0; i < 2; ++i)
            if (given(f, "sweep", fixed[i]))
                return hasel_error_set(err, HASEL_EINVAL,
                                       "%s: [sweep] %s has no effect with parameter = netlist:%s (a netlist sweep records "
                                       "stroke, energies, margins and charge time for every value)",
                                       at(f, path, "sweep", fixed[i], NULL, NULL).text, fixed[i], s->sweep_netlist_param);
        /* The same name in [drive] parameters would be overridden twice. */
        const size_t len = strlen(s->sweep_netlist_param);
        for (const char *q = s->netlist_params; *q != '\0'; ++q)
            if ((q == s->netlist_params || isspace((unsigned char)q[-1])) && strncasecmp(q, s->sweep_netlist_param, len) == 0 &&
                q[len] == '=')
                return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] parameters sets %s, which [sweep] parameter sweeps",
                                       at(f, path, "drive", "parameters", NULL, NULL).text, s->sweep_netlist_param);
        return HASEL_OK;
    }
    const int knob = s->sweep_parameter == HASEL_SWEEP_RTOL || s->sweep_parameter == HASEL_SWEEP_MAX_STEP;
    if (s->sweep_record == HASEL_RECORD_ACCURACY && !knob)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [sweep] record = accuracy needs parameter = rtol or max_step",
                               at(f, path, "sweep", "record", NULL, NULL).text);
    if (given(f, "sweep", "reference_strain") && s->sweep_record != HASEL_RECORD_SHORTENING_VELOCITY)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [sweep] reference_strain is given but [sweep] record = %s (it is for shortening_velocity)",
                               at(f, path, "sweep", "reference_strain", NULL, NULL).text, record_names[s->sweep_record]);
    return HASEL_OK;
}

/* [severity] and [muscle] keys belong to their analyses; the muscle's model files are read here. */
static int check_analysis_sections(scene_file *f, const char *path, hasel_error *err)
{
    hasel_scene *s = &f->s;
    static const struct { const char *section; int analysis; } owners[] = {
        {"severity", HASEL_ANALYSIS_SEVERITY}, {"muscle", HASEL_ANALYSIS_MUSCLE},
        {"frequency_response", HASEL_ANALYSIS_FREQUENCY_RESPONSE}};
    for (size_t i = 0; i < NKEYS; ++i)
        for (size_t j = 0; j < sizeof owners / sizeof owners[0]; ++j)
            if (f->seen[i] && strcmp(scene_keys[i].section, owners[j].section) == 0 && s->analysis != owners[j].analysis)
                return hasel_error_set(err, HASEL_EINVAL, "%s:%u: [%s] %s is given but [scene] analysis = %s (it is for %s)",
                                       path, f->seen[i], owners[j].section, scene_keys[i].name,
                                       analysis_names[s->analysis], analysis_names[owners[j].analysis]);
    /* The pocket corrects the quasi-static stroke; the dynamics keep the ideal kinematics. */
    if (given(f, "fibre", "pocket") && s->analysis != HASEL_ANALYSIS_CURVE)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [fibre] pocket has no effect with analysis = %s (it corrects the "
                               "quasi-static curve: analysis = curve)",
                               at(f, path, "fibre", "pocket", NULL, NULL).text, analysis_names[s->analysis]);
    if (s->pocket && !(s->design.film.youngs_modulus > 0.0))
        return hasel_error_set(err, HASEL_EINVAL, "%s: [fibre] pocket = on needs the film's youngs_modulus (film '%s' has "
                               "none)",
                               at(f, path, "fibre", "pocket", NULL, NULL).text, s->design.film.name);
    if (s->analysis == HASEL_ANALYSIS_MUSCLE && given(f, "fibre", "count"))
        return hasel_error_set(err, HASEL_EINVAL, "%s: [fibre] count is given with analysis = muscle: give [muscle] fibres",
                               at(f, path, "fibre", "count", NULL, NULL).text);
    int st = HASEL_OK;
    if (given(f, "muscle", "reference") && (st = hasel_muscle_load(f->muscle_reference, &s->muscle_reference, err))) {
        hasel_error_prefix(err, "%s: [muscle] reference", at(f, path, "muscle", "reference", NULL, NULL).text);
        return st;
    }
    if (given(f, "muscle", "compare_design") && (st = hasel_design_load(f->compare_design, &s->compare_design, err)))
        hasel_error_prefix(err, "%s: [muscle] compare_design", at(f, path, "muscle", "compare_design", NULL, NULL).text);
    return st;
}

/* [sweep] parameter: one of parameter_names, or netlist:NAME for a .param of the driver netlist. */
static int sweep_parameter(scene_file *f, const char *path, hasel_error *err)
{
    hasel_scene *s = &f->s;
    if (!given(f, "sweep", "parameter")) return HASEL_OK;
    const char *v = f->sweep_parameter;
    for (int i = 0; parameter_names[i] != NULL; ++i)
        if (strcmp(v, parameter_names[i]) == 0) {
            s->sweep_parameter = i;
            return HASEL_OK;
        }
    if (strncmp(v, "netlist:", 8) == 0) {
        const char *name = v + 8;
        int ok = (isalpha((unsigned char)name[0]) || name[0] == '_') && strlen(name) < sizeof s->sweep_netlist_param;
        for (const char *c = name; ok && *c; ++c) ok = isalnum((unsigned char)*c) || *c == '_';
        if (!ok)
            return hasel_error_set(err, HASEL_EINVAL, "%s: [sweep] parameter = '%s': NAME in netlist:NAME is a .param name "
                                   "(letters, digits and _, starting with a letter)",
                                   at(f, path, "sweep", "parameter", NULL, NULL).text, v);
        s->sweep_parameter = HASEL_SWEEP_NETLIST;
        snprintf(s->sweep_netlist_param, sizeof s->sweep_netlist_param, "%s", name);
        return HASEL_OK;
    }
    char list[160] = "";
    for (int i = 0; parameter_names[i] != NULL; ++i)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s, ", parameter_names[i]);
    return hasel_error_set(err, HASEL_EINVAL, "%s: [sweep] parameter = '%s': must be one of %snetlist:NAME",
                           at(f, path, "sweep", "parameter", NULL, NULL).text, v, list);
}

/* A netlist drive's length and step cap come from its `.tran tstep tstop [tstart [tmax]]` unless the
 * scene gives [solver] t_end / max_step (SPICE's convention: the analysis card sets the run). */
static int netlist_timing(scene_file *f, const char *path, const hasel_netlist *nl, hasel_error *err)
{
    hasel_scene *s = &f->s;
    const int t_end = given(f, "solver", "t_end") != 0, max_step = given(f, "solver", "max_step") != 0;
    hasel_netlist_tran tr;
    int rc = hasel_netlist_tran_find(nl, &tr, err);
    if (rc != HASEL_OK) {
        hasel_error_prefix(err, "%s: [drive] netlist", at(f, path, "drive", "netlist", NULL, NULL).text);
        return rc;
    }
    if (!t_end && !tr.present)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [drive] netlist %s has no .tran: give [solver] t_end (or a `.tran tstep tstop` card)",
                               at(f, path, "drive", "netlist", NULL, NULL).text, s->netlist);
    if (!t_end) s->t_end = tr.tstop;
    if (!max_step && tr.present && tr.has_tmax) s->max_step = tr.tmax;
    return HASEL_OK;
}

/* [drive] parameters must name .param cards the netlist has, within their *@range: checked here
 * too, so that the message names the scene's line (the run checks the netlist it runs again). */
static int netlist_params_known(scene_file *f, const char *path, const hasel_netlist *nl, hasel_error *err)
{
    char **lines = NULL;
    size_t n = 0;
    int rc = hasel_netlist_params_lines(nl, f->s.netlist_params, &lines, &n, err);
    for (size_t i = 0; i < n; ++i) free(lines[i]);
    free(lines);
    if (rc != HASEL_OK) hasel_error_prefix(err, "%s: [drive] parameters", at(f, path, "drive", "parameters", NULL, NULL).text);
    return rc;
}

/* What the scene takes from its netlist (the .tran, the .param names), reading it once. */
static int netlist_checks(scene_file *f, const char *path, hasel_error *err)
{
    hasel_scene *s = &f->s;
    const int t_end = given(f, "solver", "t_end") != 0, max_step = given(f, "solver", "max_step") != 0;
    const int timing = !(t_end && max_step), params = given(f, "drive", "parameters") != 0;
    if (s->drive_kind != HASEL_DRIVE_NETLIST || !(timing || params)) return HASEL_OK;
    struct stat st;
    if (stat(s->netlist, &st) == 0 && !S_ISREG(st.st_mode))
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] netlist = '%s': not a regular file",
                               at(f, path, "drive", "netlist", NULL, NULL).text, s->netlist);
    hasel_netlist *nl = NULL;
    int rc = hasel_netlist_read(s->netlist, &nl, err);
    /* Without the netlist's length to find, a netlist that cannot be read is the run's error. */
    if (rc == HASEL_ENOENT && (t_end || !timing)) {
        hasel_error_clear(err);
        return HASEL_OK;
    }
    if (rc != HASEL_OK) hasel_error_prefix(err, "%s: [drive] netlist", at(f, path, "drive", "netlist", NULL, NULL).text);
    if (rc == HASEL_OK && timing) rc = netlist_timing(f, path, nl, err);
    if (rc == HASEL_OK && params) rc = netlist_params_known(f, path, nl, err);
    hasel_netlist_free(nl);
    return rc;
}

static int load(scene_file *f, const char *path, hasel_error *err)
{
    hasel_scene *s = &f->s;
    hasel_scene_defaults(s);
    /* An effect not named is off; see below for the transient's two. */
    hasel_effect_set(s, "effects", "inertia", 0.0, NULL);
    hasel_effect_set(s, "effects", "viscous", 0.0, NULL);
    int n = snprintf(s->path, sizeof s->path, "%s", path);
    if (n < 0 || (size_t)n >= sizeof s->path) return hasel_error_set(err, HASEL_EINVAL, "scene path is too long");

    memcpy(f->keys, scene_keys, sizeof scene_keys);
    const size_t nopt = hasel_optimize_keys(f->keys + NKEYS, SCENE_KEYS_MAX - NKEYS, offsetof(scene_file, s.optimize));
    if (nopt == 0) return hasel_error_set(err, HASEL_EINTERNAL, "the scene's key table is full: raise SCENE_KEYS_MAX");
    f->nkeys = NKEYS + nopt;
    const size_t nfx = hasel_effect_scene_keys(f->keys + f->nkeys, SCENE_KEYS_MAX - f->nkeys, offsetof(scene_file, s));
    if (nfx == 0) return hasel_error_set(err, HASEL_EINTERNAL, "the scene's key table is full: raise SCENE_KEYS_MAX");
    f->nkeys += nfx;
    size_t ncap = 0;
    for (const hasel_capacitance_type *const *t = hasel_capacitance_types; *t != NULL; ++t) {
        if (ncap == CAPACITANCE_NAMES_MAX) return hasel_error_set(err, HASEL_EINTERNAL, "too many capacitance models");
        if (*t == s->capacitance) f->capacitance = (int)ncap;
        f->capacitance_names[ncap++] = (*t)->name;
    }
    f->capacitance_names[ncap] = NULL;
    for (size_t i = 0; i < NKEYS; ++i)
        if (strcmp(f->keys[i].section, "effects") == 0 && strcmp(f->keys[i].name, "capacitance") == 0)
            f->keys[i].names = f->capacitance_names;

    int st = hasel_ini_load(path, f->keys, f->nkeys, f, f->seen, err);
    if (st == HASEL_OK) st = sweep_parameter(f, path, err);
    if (st != HASEL_OK) return st;

    if (!given(f, "scene", "name")) {
        if ((st = default_name(path, s->name, sizeof s->name, err))) return st;
        if ((st = hasel_scene_name_check(s->name, err))) {
            hasel_error_prefix(err, "%s: the file name makes the scene's name: give [scene] name; the file name", path);
            return st;
        }
    } else if (s->name[0] == '\0') {
        return hasel_error_set(err, HASEL_EINVAL, "%s: [scene] name is empty", at(f, path, "scene", "name", NULL, NULL).text);
    } else if ((st = hasel_scene_name_check(s->name, err))) {
        hasel_error_prefix(err, "%s: [scene] name", at(f, path, "scene", "name", NULL, NULL).text);
        return st;
    }
    if ((st = build_design(f, path, err))) return st;
    /* One voltage: [drive] voltage is the design's, in place of the design file's. Both keys
     * would be two values for one quantity. */
    if (given(f, "drive", "voltage") && given(f, "fibre", "voltage"))
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [drive] voltage and [fibre] voltage are both given: the fibre's voltage is the "
                               "drive's plateau, give one of them",
                               at(f, path, "drive", "voltage", NULL, NULL).text);
    if (given(f, "drive", "voltage")) s->design.fibre.voltage = f->drive_voltage;
    s->capacitance = hasel_capacitance_find(f->capacitance_names[f->capacitance]);
    if (s->capacitance == NULL) return hasel_error_set(err, HASEL_EINTERNAL, "capacitance model lost");

    for (size_t i = 0; i < nfx; ++i) s->effect_values.line[i] = f->seen[NKEYS + nopt + i];
    if (s->analysis != HASEL_ANALYSIS_CURVE && !given(f, "effects", "inertia") && !given(f, "effects", "viscous")) {
        hasel_effect_set(s, "effects", "inertia", 1.0, NULL);
        hasel_effect_set(s, "effects", "viscous", 1.0, NULL);
    }

    static const char *const times[] = {"ramp", "hold", "fall"};
    const double tv[] = {s->ramp, s->hold, s->fall};
    for (size_t i = 0; i < 3; ++i)
        if (tv[i] > 0.0 && tv[i] < T_MIN)
            return hasel_error_set(err, HASEL_ERANGE, "%s: [drive] %s = %g s: must be 0 (a step) or at least %g s",
                                   at(f, path, "drive", times[i], NULL, NULL).text, times[i], tv[i], T_MIN);
    if ((st = check_drive(f, path, err))) return st;
    if ((st = check_waveform(f, path, err))) return st;
    if ((st = check_frequency_response(f, path, err))) return st;
    if ((st = resolve_include_path(f, path, err))) return st;
    if ((st = check_sweep(f, path, err))) return st;
    if ((st = check_effects(f, path, err))) return st;
    if ((st = check_analysis_sections(f, path, err))) return st;
    const hasel_fibre *fd = &s->design.fibre;
    const double design[HASEL_OPT_NPARAM] = {fd->width, fd->alpha0, fd->thickness, fd->voltage};
    if ((st = hasel_optimize_config_finish(&s->optimize, f->seen + NKEYS, path, s->analysis == HASEL_ANALYSIS_OPTIMIZE,
                                           s->drive_kind == HASEL_DRIVE_NETLIST, hasel_load_force(s), design, err)))
        return st;

    if (!given(f, "solver", "t_end") && s->drive_kind != HASEL_DRIVE_NETLIST) {
        /* A settled waveform: its last kink and the ring-down; a periodic one: five periods. */
        const hasel_drive d = {.waveform = s->waveform, .ramp = s->ramp, .hold = s->hold, .fall = s->fall,
                               .points = s->drive_points, .npoints = s->drive_npoints};
        const int periodic = s->waveform == HASEL_WAVE_SINE || s->waveform == HASEL_WAVE_SQUARE;
        s->t_end = periodic && s->frequency > 0.0 ? 5.0 / s->frequency : hasel_drive_last_breakpoint(&d) + T_END_MARGIN;
    }
    if ((st = netlist_checks(f, path, err))) return st;
    if (!given(f, "output", "dir")) snprintf(s->output_dir, sizeof s->output_dir, "out/%s", s->name);
    return HASEL_OK;
}

int hasel_scene_load(const char *path, hasel_scene *scene, hasel_error *err)
{
    scene_file *f = calloc(1, sizeof *f); /* four path buffers and the sweep: keep them off the stack */
    if (f == NULL) return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", path);
    int s = load(f, path, err);
    if (s == HASEL_OK) *scene = f->s;
    free(f);
    return s;
}

hasel_fibre hasel_scene_fibre(const hasel_scene *s) { return s->design.fibre; }

void hasel_scene_set_fibre(hasel_scene *s, const hasel_fibre *f) { s->design.fibre = *f; }
