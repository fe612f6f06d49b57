/*
 * tpj_last_error's buffer contract: with buffer NULL (len 0 or not) it only returns the
 * length; len 1 writes just the NUL; every len from 2 to past the end copies
 * min(len - 1, length) bytes, always NUL-terminates and writes nothing beyond len bytes;
 * the return value is always the full length in bytes (also for a long, non-ASCII
 * message); successful calls (TPJ_OK and TPJ_CLAMPED) keep the message; a new failure
 * replaces it entirely; a thread that never failed has the empty message.
 *
 *   last_error
 */
#include <pthread.h>

#include "fixtures.h"

#define CANARY 'x'

static void check_contract(const char *expected) {
    size_t length = strlen(expected);
    CHECK(tpj_last_error(NULL, 0) == length, "length %zu, expected %zu", tpj_last_error(NULL, 0), length);
    CHECK(tpj_last_error(NULL, 100) == length, "NULL buffer with len 100");
    static char buf[8192];
    for (size_t len = 1; len <= length + 2 && len + 1 < sizeof buf; ++len) {
        memset(buf, CANARY, sizeof buf);
        size_t got = tpj_last_error(buf, len);
        size_t copied = len - 1 < length ? len - 1 : length;
        CHECK(got == length, "len %zu: returned %zu, full length %zu", len, got, length);
        CHECK(buf[copied] == '\0', "len %zu: no NUL at %zu", len, copied);
        CHECK(memcmp(buf, expected, copied) == 0, "len %zu: not the message's first %zu bytes", len, copied);
        CHECK(buf[len] == CANARY, "len %zu: wrote beyond the buffer", len);
        if (check_failures) return; /* one report is enough */
    }
    /* len 0 with a buffer: nothing written. */
    memset(buf, CANARY, 4);
    CHECK(tpj_last_error(buf, 0) == length && buf[0] == CANARY, "len 0 wrote to the buffer");
}

static void *fresh_thread(void *arg) {
    char buf[16];
    memset(buf, CANARY, sizeof buf);
    size_t *length = arg;
    *length = tpj_last_error(buf, sizeof buf);
    if (buf[0] != '\0') *length = 9999;
    return NULL;
}

int main(void) {
    /* Before any failure: the empty message. */
    check_contract("");

    TpjPath *path = NULL;
    const double w[4] = {0.0, 0.0, 1.0, 1.0};
    CHECK_OK(tpj_path_from_waypoints(w, 2, 2, &path));
    size_t dof = 0;
    CHECK(tpj_path_dof(path, NULL) == TPJ_ERR_NULL_POINTER, "tpj_path_dof(path, NULL)");
    const char *expected = "tpj_path_dof: argument `dof` is NULL";
    check_contract(expected);

    /* Successes keep it, TPJ_CLAMPED included. */
    double q[2];
    CHECK(tpj_path_dof(path, &dof) == TPJ_OK, "tpj_path_dof");
    CHECK(tpj_path_eval(path, 1e9, q, NULL, NULL, NULL) == TPJ_CLAMPED, "clamped eval");
    tpj_path_free(NULL);
    check_contract(expected);

    /* A long message with non-ASCII bytes (a file name of 3000 two-byte characters): the
     * length is in bytes, the copy is truncated to the buffer. */
    static char file[6200];
    strcpy(file, "/nonexistent/");
    for (int i = 0; i < 3000; ++i) strcat(file, "\xc3\xa9"); /* e acute in UTF-8 */
    strcat(file, ".urdf");
    TpjRobot *robot = NULL;
    CHECK(tpj_robot_load_urdf(file, NULL, NULL, &robot) == TPJ_ERR_IO, "loading a missing file");
    size_t long_length = tpj_last_error(NULL, 0);
    static char whole[8192];
    CHECK(tpj_last_error(whole, sizeof whole) == long_length && strlen(whole) == long_length &&
              strstr(whole, file) != NULL,
          "message of %zu bytes does not hold the file name of %zu", long_length, strlen(file));
    char small[100];
    memset(small, CANARY, sizeof small);
    CHECK(tpj_last_error(small, 64) == long_length && strlen(small) == 63 && small[64] == CANARY,
          "truncated long message");

    /* A shorter failure replaces the longer message completely. */
    CHECK(tpj_path_dof(NULL, &dof) == TPJ_ERR_NULL_POINTER, "tpj_path_dof(NULL, &dof)");
    check_contract("tpj_path_dof: argument `path` is NULL");

    /* A thread that never failed sees no message, whatever this one has. */
    size_t other = 12345;
    pthread_t t;
    CHECK(pthread_create(&t, NULL, fresh_thread, &other) == 0, "pthread_create");
    pthread_join(t, NULL);
    CHECK(other == 0, "a fresh thread's message has length %zu", other);

    tpj_path_free(path);
    return finish("tpj_last_error keeps its buffer contract");
}
