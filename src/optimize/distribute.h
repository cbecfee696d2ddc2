/* Spreading a batch of independent evaluations over MPI ranks (docs/optimisation.md). Every rank
 * runs the same strategy from the same seed and so asks for the same candidates; each evaluates
 * a contiguous block of the batch and an all-gather gives every rank all results, so every rank
 * tells the same numbers and the result does not depend on the number of ranks. Built without
 * MPI (or run without mpirun) it is one process: rank 0 of 1. The only state is MPI's own. */
#ifndef HASEL_DISTRIBUTE_H
#define HASEL_DISTRIBUTE_H

#include <stddef.h>

#include "cost.h"

/* MPI_Init when the process was started by an MPI launcher (Open MPI, MPICH, PMIx environment);
 * otherwise nothing, so a plain run never starts MPI. Returns the number of ranks. */
int hasel_mpi_begin(int *argc, char ***argv);
/* MPI_Finalize if hasel_mpi_begin initialised MPI. */
void hasel_mpi_end(void);
int hasel_mpi_rank(void);
int hasel_mpi_size(void);
/* 1 if this build has MPI support. */
int hasel_mpi_available(void);

/* Evaluates item i with fn(user, i, &out[i], err) for the items of this rank's block, then
 * shares all results with all ranks. A failure on any rank fails every rank, with the message of
 * the lowest failing rank. */
typedef int (*hasel_eval_fn)(void *user, size_t index, hasel_cost_terms *out, hasel_error *err);
int hasel_mpi_map(size_t count, hasel_eval_fn fn, void *user, hasel_cost_terms *out, hasel_error *err);

/* The same for items of any type made of doubles only (size: bytes per item, a multiple of
 * sizeof(double)): fn fills the item at out. */
typedef int (*hasel_item_fn)(void *user, size_t index, void *out, hasel_error *err);
int hasel_mpi_map_items(size_t count, size_t size, hasel_item_fn fn, void *user, void *out, hasel_error *err);

#endif
