/* haselsim public API: everything a program needs to compute with Peano-HASEL fibres.
 * Conventions: SI units; functions that can fail return an enum hasel_status and fill a
 * caller-owned hasel_error; whoever allocates frees (_alloc / _free pairs); no global state.
 * A program using the library calls gsl_set_error_handler_off() once at start (as the haselsim
 * command does): haselsim checks every GSL status itself, and GSL's default handler aborts. */
#ifndef HASELSIM_H
#define HASELSIM_H

#include "status.h"
#include "units.h"
#include "fibre/fibre.h"
#include "fibre/geometry.h"
#include "fibre/capacitance.h"
#include "fibre/force.h"
#include "fibre/breakdown.h"
#include "fibre/energy.h"
#include "muscle/muscle.h"
#include "muscle/frechet.h"
#include "scene/inifile.h"
#include "scene/modelfile.h"
#include "scene/scene.h"
#include "analysis/curve.h"
#include "analysis/ringdown.h"
#include "analysis/severity.h"
#include "analysis/bundle.h"
#include "analysis/analysis.h"
#include "report/outfile.h"
#include "report/plot.h"
#include "report/curve_report.h"
#include "circuit/ngspice_bridge.h"
#include "circuit/netlist.h"

#endif
