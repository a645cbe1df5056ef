/* fuzz.h -- shared pieces of the fuzz harnesses (fuzz/fuzz_*.c).
 *
 * Each harness defines LLVMFuzzerTestOneInput() (and may define
 * LLVMFuzzerInitialize()).  The same harness links either with libFuzzer
 * (clang -fsanitize=fuzzer, scripts/fuzz.sh) or with fuzz/replay.c, a plain
 * main() that feeds it every file of its corpus and regression folders (ctest
 * fuzz_regressions_*, gcc, normal and ASan builds).
 *
 * A harness must free everything it is given (LeakSanitizer is on) and checks
 * the contracts the header states: a failure comes with a message, a reader
 * that fails leaves its outputs as they were, a success is well formed.  A
 * broken contract aborts, which libFuzzer reports as a crash.
 */
#ifndef SOMAC_FUZZ_H
#define SOMAC_FUZZ_H

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* Abort with the harness, file and line if cond is false. */
#define FUZZ_CHECK(cond) \
    ((cond) ? (void)0 : fuzz_fail(__FILE__, __LINE__, #cond))
void fuzz_fail(const char *file, int line, const char *what) __attribute__((noreturn));

/* The input as a file for readers that take a path: a memfd (nothing on
 * disk), rewritten for every input; returns "/proc/self/fd/N". */
const char *fuzz_file(const uint8_t *data, size_t size);

/* The input as a malloc'ed NUL-terminated string of exactly its length + 1
 * bytes (so a read past the end is caught); embedded NULs end it early.
 * Free with free(). */
char *fuzz_string(const uint8_t *data, size_t size);

/* Message buffer contract: after a failure msg holds a non-empty,
 * NUL-terminated text within its size.  Call fuzz_msg_reset() before. */
#define FUZZ_MSG 512
void fuzz_msg_reset(char *msg, size_t n);
void fuzz_msg_check(const char *msg, size_t n);

/* Checks of the hardening contract of issue 8 that the parsers do not keep
 * yet, by group:
 *   finite   results finite after unit scaling (quantities, camera unit,
 *            catalogue k_b and k_c, registration RMSE)
 *   message  messages of printable characters only (input echoed raw)
 *   ids      catalogue ids non-empty
 *   range    a one-value sweep axis has TO == FROM
 * All on by default (they hold since the issue-8 fixes); SOMAC_FUZZ_STRICT=0
 * switches them off, a list ("finite,message") keeps only those groups. */
int fuzz_strict(const char *group);

#endif
