/* aiauv.h from C (C99, -pedantic): the header compiles as C, links, and reports errors. */
#include "aiauv.h"

#include <stdio.h>
#include <string.h>

int main(void) {
  AiauvController *c = NULL;
  AiauvOptions o = {NULL, 0, 500.0};
  AiauvStatus s = aiauv_controller_from_builtin("no-such-scenario", &o, &c);
  if (s != AIAUV_STATUS_SCENARIO || c != NULL ||
      strstr(aiauv_last_error_message(), "paper-case2") == NULL) {
    fprintf(stderr, "FAIL: C: %s: %s\n", aiauv_status_name(s), aiauv_last_error_message());
    return 1;
  }
  if (aiauv_abi_version() / 10000 != AIAUV_ABI_VERSION / 10000) {
    fprintf(stderr, "FAIL: C: ABI version %u, header %u\n", aiauv_abi_version(), AIAUV_ABI_VERSION);
    return 1;
  }
  printf("C: %s: %s\n", aiauv_status_name(s), aiauv_last_error_message());
  return 0;
}
