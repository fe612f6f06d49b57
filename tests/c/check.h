/* Assertion helpers of the C tests: print where and why, count failures. */
#ifndef TPJ_TESTS_CHECK_H
#define TPJ_TESTS_CHECK_H

#include <stdio.h>
#include <string.h>

#include "tpj.h"

static int check_failures = 0;

#define CHECK(cond, ...)                                                   \
    do {                                                                   \
        if (!(cond)) {                                                     \
            fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                  \
            fprintf(stderr, "\n");                                         \
            ++check_failures;                                              \
        }                                                                  \
    } while (0)

/* The call returns `expected` and tpj_last_error() contains `needle`. */
#define CHECK_ERROR(call, expected, needle)                                \
    do {                                                                   \
        TpjStatus got_ = (call);                                           \
        char msg_[1024] = "";                                              \
        tpj_last_error(msg_, sizeof msg_);                                 \
        CHECK(got_ == (expected), "%s returned %s, expected %s (%s)", #call, \
              tpj_status_name(got_), tpj_status_name(expected), msg_);      \
        CHECK(strstr(msg_, (needle)) != NULL, "message of %s lacks \"%s\": %s", #call, (needle), msg_); \
    } while (0)

#endif
