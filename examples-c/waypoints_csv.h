/*
 * A small reader for the waypoint CSV files of robots/paths/: an optional header line,
 * then one comma-separated row of doubles per waypoint (rad). Header-only, for the
 * examples and the C tests.
 */
#ifndef TPJ_EXAMPLES_WAYPOINTS_CSV_H
#define TPJ_EXAMPLES_WAYPOINTS_CSV_H

#include <stdio.h>
#include <stdlib.h>

#define WAYPOINTS_MAX_ROWS 512
#define WAYPOINTS_MAX_JOINTS 32

/* Reads `file` into `w` (row-major, at least WAYPOINTS_MAX_ROWS * WAYPOINTS_MAX_JOINTS
 * doubles). Returns 0 and sets *n, *dof on success; -1 on a missing file, a ragged row
 * or fewer than two rows. */
static inline int waypoints_read_csv(const char *file, double *w, size_t *n, size_t *dof) {
    FILE *f = fopen(file, "r");
    if (!f) return -1;
    char line[4096];
    *n = 0;
    *dof = 0;
    int first = 1;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || line[0] == '\n' || line[0] == '\r') continue;
        double row[WAYPOINTS_MAX_JOINTS];
        size_t j = 0;
        char *p = line, *end = line;
        while (j < WAYPOINTS_MAX_JOINTS) {
            row[j] = strtod(p, &end);
            if (end == p) break;
            ++j;
            while (*end == ' ') ++end;
            if (*end != ',') break;
            p = end + 1;
        }
        if (j == 0 && first) { first = 0; continue; } /* header line */
        first = 0;
        if (*dof == 0) *dof = j;
        if (j != *dof || *n >= WAYPOINTS_MAX_ROWS) { fclose(f); return -1; }
        for (size_t k = 0; k < j; ++k) w[*n * j + k] = row[k];
        ++*n;
    }
    fclose(f);
    return *n >= 2 ? 0 : -1;
}

#endif
