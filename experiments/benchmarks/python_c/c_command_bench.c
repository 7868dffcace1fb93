/* Time of NAME_command per step on recorded observations (run.py).
 *   c_command_bench FILE REPEATS   FILE: rows of 6 numbers ("reset" between episodes)
 * Prints the best-of-5 median ns per step and a checksum of the commands. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "paper.h"

#define MAX_ROWS 200000

static paper_observation rows[MAX_ROWS];
static int reset_before[MAX_ROWS];

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int compare(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return x < y ? -1 : x > y;
}

int main(int argc, char** argv) {
  FILE* f;
  char word[64];
  int n = 0, pending_reset = 1, repeats, r, k, i;
  double times[5], checksum = 0.0;
  if (argc != 3) return 2;
  f = fopen(argv[1], "r");
  if (!f) return 2;
  repeats = atoi(argv[2]);
  while (n < MAX_ROWS && fscanf(f, "%63s", word) == 1) {
    if (strcmp(word, "reset") == 0) {
      pending_reset = 1;
      continue;
    }
    rows[n].goal_distance_m = strtod(word, NULL);
    if (fscanf(f, "%lf %lf %lf %lf %lf", &rows[n].goal_heading_rad, &rows[n].sector_left_m, &rows[n].sector_center_m,
               &rows[n].sector_right_m, &rows[n].obstacle_distance_m) != 5) return 2;
    reset_before[n++] = pending_reset;
    pending_reset = 0;
  }
  fclose(f);
  for (k = 0; k < 5; ++k) {
    paper_state state;
    const double t0 = now_s();
    for (r = 0; r < repeats; ++r) {
      for (i = 0; i < n; ++i) {
        double v, w;
        if (reset_before[i]) paper_reset(&state);
        paper_command(&state, &rows[i], &v, &w);
        checksum += v + w;
      }
    }
    times[k] = (now_s() - t0) / ((double)repeats * n) * 1e9;
  }
  qsort(times, 5, sizeof times[0], compare);
  printf("%.2f %.17g\n", times[2], checksum);
  return 0;
}
