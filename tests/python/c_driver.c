/* Test driver of an exported controller (tests/python/test_export_c.py).
 *   driver infer N_IN N_OUT    stdin: rows of N_IN numbers; stdout: N_OUT hex doubles per row
 *                              (NAME_infer_r, one state for all rows, as `flctune infer`)
 *   driver command             stdin: "reset" or 6 numbers (goal_distance goal_heading left center
 *                              right obstacle); stdout: v w as hex doubles
 * malloc, calloc, realloc and free abort while the controller runs (the no-heap check);
 * outside it they forward to glibc (stdio needs them). Compiled with -DNAME=prefix. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include CONTROLLER_HEADER

#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)
#define FN(suffix) CAT(NAME, suffix)

extern void* __libc_malloc(size_t);
extern void* __libc_calloc(size_t, size_t);
extern void* __libc_realloc(void*, size_t);
extern void __libc_free(void*);
static volatile int armed = 0;
static void trap(const char* what) {
  if (armed) {
    fprintf(stderr, "heap use inside the controller: %s\n", what);
    abort();
  }
}
void* malloc(size_t n) { trap("malloc"); return __libc_malloc(n); }
void* calloc(size_t n, size_t m) { trap("calloc"); return __libc_calloc(n, m); }
void* realloc(void* p, size_t n) { trap("realloc"); return __libc_realloc(p, n); }
void free(void* p) { trap("free"); __libc_free(p); }

int main(int argc, char** argv) {
  if (argc >= 4 && strcmp(argv[1], "infer") == 0) {
    const int n_in = atoi(argv[2]), n_out = atoi(argv[3]);
    double in[64], out[64];
    FN(_engine_state) state;
    FN(_engine_reset)(&state);
    for (;;) {
      int i;
      for (i = 0; i < n_in; ++i) {
        if (scanf("%lf", &in[i]) != 1) return 0;
      }
      armed = 1;
      FN(_infer_r)(&state, in, out);
      armed = 0;
      for (i = 0; i < n_out; ++i) printf("%a%c", out[i], i + 1 == n_out ? '\n' : ' ');
    }
  }
#ifdef HAS_COMMAND
  if (argc >= 2 && strcmp(argv[1], "command") == 0) {
    FN(_state) state;
    FN(_observation) o;
    char word[64];
    double v, w;
    FN(_reset)(&state);
    while (scanf("%63s", word) == 1) {
      if (strcmp(word, "reset") == 0) {
        FN(_reset)(&state);
        continue;
      }
      o.goal_distance_m = strtod(word, NULL);
      if (scanf("%lf %lf %lf %lf %lf", &o.goal_heading_rad, &o.sector_left_m, &o.sector_center_m,
                &o.sector_right_m, &o.obstacle_distance_m) != 5) return 2;
      armed = 1;
      FN(_command)(&state, &o, &v, &w);
      armed = 0;
      printf("%a %a\n", v, w);
    }
    return 0;
  }
#endif
  fprintf(stderr, "usage: driver infer N_IN N_OUT | driver command\n");
  return 2;
}
