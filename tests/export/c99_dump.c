/* Compiled as strict C99 with -Werror against the generated C header (tests/CMakeLists), and
 * run by roundtrip_test.cpp: prints every number of the header with 17 significant digits. */
#include <stdio.h>

#include "fuel_cell_embedded.h"

static void dump(const char* name, const double* v, int count) {
  int i;
  printf("%s", name);
  for (i = 0; i < count; ++i) printf(" %.17g", v[i]);
  printf("\n");
}

int main(void) {
  const stabilis_fuel_cell_embedded_params* p = &stabilis_fuel_cell_embedded;
  const double certificate[6] = {p->psi, p->mu, p->phi, p->eps, p->region_c, p->region_radius};
  int i;
  for (i = 0; i < STABILIS_FUEL_CELL_EMBEDDED_M; ++i) dump("K", p->K[i], STABILIS_FUEL_CELL_EMBEDDED_N);
  dump("x_star", p->x_star, STABILIS_FUEL_CELL_EMBEDDED_N);
  dump("u_star", p->u_star, STABILIS_FUEL_CELL_EMBEDDED_M);
  dump("u_min", p->u_min, STABILIS_FUEL_CELL_EMBEDDED_M);
  dump("u_max", p->u_max, STABILIS_FUEL_CELL_EMBEDDED_M);
  dump("rate_limit", p->rate_limit, STABILIS_FUEL_CELL_EMBEDDED_M);
  dump("sample_period", &p->sample_period, 1);
  dump("certificate", certificate, 6);
  printf("certified %d\n", p->certified);
  printf("names %s %s\n", p->state_names[0], p->input_names[2]);
  {
    /* The period check the C++ runtime makes (roundtrip_test.cpp asks it the same). */
    const double ts = p->sample_period;
    const double elapsed[6] = {ts, ts * (1 + 5e-4), ts * (1 - 5e-4), ts * 1.01, 0.0, ts * 0.5};
    printf("period_ok");
    for (i = 0; i < 6; ++i) printf(" %d", stabilis_fuel_cell_embedded_period_ok(elapsed[i], 1e-3));
    printf("\n");
  }
  return 0;
}
