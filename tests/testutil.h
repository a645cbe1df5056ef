/* testutil.h -- what every test program shares: running its Check suite and,
 * for those that write files, a temporary directory removed at the end. */
#ifndef SOMAC_TESTUTIL_H
#define SOMAC_TESTUTIL_H

#include <check.h>
#include <stdio.h>
#include <stdlib.h>

/* Run suite s; the exit status of the test program. */
static inline int test_run(Suite *s)
{
    SRunner *r = srunner_create(s);
    srunner_run_all(r, CK_NORMAL);
    int failed = srunner_ntests_failed(r);
    srunner_free(r);
    return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}

/* As test_run, inside the fresh directory made from tmpl ("...XXXXXX"). */
static inline int test_run_in_tmpdir(Suite *s, char *tmpl)
{
    if (!mkdtemp(tmpl)) {
        perror("mkdtemp");
        return EXIT_FAILURE;
    }
    int rc = test_run(s);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpl);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmpl);
    return rc;
}

#endif
