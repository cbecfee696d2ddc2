/* haselsim public API: everything a program needs to compute with Peano-HASEL fibres.
 * Conventions: SI units; functions that can fail return an enum hasel_status and fill a
 * caller-owned hasel_error; whoever allocates frees (_alloc / _free pairs); no global state. */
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
#include "analysis/curve.h"
#include "report/outfile.h"
#include "report/plot.h"
#include "report/curve_report.h"

#endif
