/* test_error.c — the ofm_error helpers. */
#include "ofm/error.h"
#include "testutil.h"

#include <string.h>

int main(void)
{
    ofm_error e;
    ofm_error_clear(&e);
    CHECK(e.code == OFM_OK && e.msg[0] == '\0');
    CHECK(ofm_error_set(&e, OFM_EFORMAT, "bad %s at %d", "header", 12) == OFM_EFORMAT);
    CHECK(strcmp(e.msg, "bad header at 12") == 0);
    ofm_error_prefix(&e, "%s: ", "x.c3d");
    CHECK(strcmp(e.msg, "x.c3d: bad header at 12") == 0);
    CHECK(ofm_error_set(NULL, OFM_EIO, "ignored") == OFM_EIO);
    return test_finish();
}
