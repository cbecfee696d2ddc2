/* Batch evaluation over MPI ranks, or in one process (see distribute.h). */
#define _POSIX_C_SOURCE 200809L /* nanosleep */
#include "distribute.h"

#include <stdlib.h>
#include <time.h>

#ifdef HASEL_HAVE_MPI
#include <mpi.h>
#endif

_Static_assert(sizeof(hasel_cost_terms) % sizeof(double) == 0, "hasel_cost_terms must be doubles only");

int hasel_mpi_available(void)
{
#ifdef HASEL_HAVE_MPI
    return 1;
#else
    return 0;
#endif
}

#ifdef HASEL_HAVE_MPI
static int mpi_running(void)
{
    int init = 0, fin = 0;
    MPI_Initialized(&init);
    MPI_Finalized(&fin);
    return init && !fin;
}
#endif

int hasel_mpi_begin(int *argc, char ***argv)
{
#ifdef HASEL_HAVE_MPI
    /* Launchers announce themselves in the environment; a plain run must not pay for MPI_Init
     * (Open MPI's singleton start is slow and wants a network). */
    static const char *const launched[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"};
    int under = 0;
    for (size_t i = 0; i < sizeof launched / sizeof launched[0]; ++i) under |= getenv(launched[i]) != NULL;
    if (under && !mpi_running()) MPI_Init(argc, argv);
#else
    (void)argc;
    (void)argv;
#endif
    return hasel_mpi_size();
}

void hasel_mpi_end(void)
{
#ifdef HASEL_HAVE_MPI
    if (mpi_running()) MPI_Finalize();
#endif
}

int hasel_mpi_rank(void)
{
    int r = 0;
#ifdef HASEL_HAVE_MPI
    if (mpi_running()) MPI_Comm_rank(MPI_COMM_WORLD, &r);
#endif
    return r;
}

int hasel_mpi_size(void)
{
    int n = 1;
#ifdef HASEL_HAVE_MPI
    if (mpi_running()) MPI_Comm_size(MPI_COMM_WORLD, &n);
#endif
    return n;
}

#ifdef HASEL_HAVE_MPI
/* Waits until every rank has finished its block without holding a core. In a blocking collective a
 * rank that finished first polls (Open MPI's default, and sched_yield with mpi_yield_when_idle,
 * which gives nothing back to a process of the same priority): with as many cores as ranks, or on a
 * shared machine, the poll takes the core the other rank's co-simulation child needs
 * (docs/performance.md, "MPI"). A non-blocking barrier tested between sleeps that grow from 10 us
 * to 250 us: a batch ends at most 250 us after the last rank's block (a 100-generation search's
 * 300 batches, 75 ms at worst), and a rank waiting seconds for a circuit run wakes 4000 times a
 * second for a few us each. */
static void wait_for_all(void)
{
    MPI_Request barrier;
    MPI_Ibarrier(MPI_COMM_WORLD, &barrier);
    int done = 0;
    long pause_ns = 10000;
    for (MPI_Test(&barrier, &done, MPI_STATUS_IGNORE); !done; MPI_Test(&barrier, &done, MPI_STATUS_IGNORE)) {
        const struct timespec pause = {0, pause_ns};
        nanosleep(&pause, NULL);
        if (pause_ns < 250000) pause_ns = 2 * pause_ns < 250000 ? 2 * pause_ns : 250000;
    }
}
#endif

typedef struct {
    hasel_eval_fn fn;
    void *user;
} terms_map;

static int terms_item(void *user, size_t index, void *out, hasel_error *err)
{
    const terms_map *t = user;
    return t->fn(t->user, index, out, err);
}

int hasel_mpi_map(size_t count, hasel_eval_fn fn, void *user, hasel_cost_terms *out, hasel_error *err)
{
    terms_map t = {fn, user};
    return hasel_mpi_map_items(count, sizeof *out, terms_item, &t, out, err);
}

int hasel_mpi_map_items(size_t count, size_t item_size, hasel_item_fn fn, void *user, void *out, hasel_error *err)
{
    if (item_size == 0 || item_size % sizeof(double) != 0)
        return hasel_error_set(err, HASEL_EINTERNAL, "MPI map: items of %zu bytes are not doubles only", item_size);
    const size_t item_doubles = item_size / sizeof(double);
    double *items = out;
    const size_t rank = (size_t)hasel_mpi_rank(), size = (size_t)hasel_mpi_size();
    /* Rank r's block: [r count / size, (r + 1) count / size). */
    const size_t from = rank * count / size, to = (rank + 1) * count / size;
    hasel_error mine = {0};
    int status = HASEL_OK;
    for (size_t i = from; i < to && status == HASEL_OK; ++i) status = fn(user, i, items + i * item_doubles, &mine);
    if (size == 1) {
        if (status != HASEL_OK) hasel_error_set(err, mine.status, "%s", mine.message);
        return status;
    }
#ifdef HASEL_HAVE_MPI
    wait_for_all();
    int failed_rank = status != HASEL_OK ? (int)rank : (int)size, first = 0;
    MPI_Allreduce(&failed_rank, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first < (int)size) {
        MPI_Bcast(&mine, (int)sizeof mine, MPI_BYTE, first, MPI_COMM_WORLD);
        return hasel_error_set(err, mine.status, "rank %d: %s", first, mine.message);
    }
    int *counts = malloc(2 * size * sizeof *counts);
    if (counts == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    int *displs = counts + size;
    for (size_t r = 0; r < size; ++r) {
        const size_t a = r * count / size, b = (r + 1) * count / size;
        counts[r] = (int)((b - a) * item_doubles);
        displs[r] = (int)(a * item_doubles);
    }
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, items, counts, displs, MPI_DOUBLE, MPI_COMM_WORLD);
    free(counts);
#endif
    return HASEL_OK;
}
