/* test_text.c — the case-insensitive comparisons of util/text.h that
 * labels ("Foot Strike"), contexts, option values (--side Left) and file
 * suffixes (.C3D, .OFM.c3d) go through. */
#include "util/text.h"
#include "testutil.h"

int main(void)
{
    CHECK(ofm_text_eq_nocase("Foot Strike", "foot strike"));
    CHECK(ofm_text_eq_nocase("", ""));
    CHECK(!ofm_text_eq_nocase("Left", "Lef"));
    CHECK(!ofm_text_eq_nocase("Lef", "Left"));
    CHECK(!ofm_text_eq_nocase("Left", "Right"));
    /* ASCII letters only: '@' and '`' sit beside 'A'..'Z' and 'a'..'z' */
    CHECK(!ofm_text_eq_nocase("@", "`"));
    CHECK(!ofm_text_eq_nocase("\xc3\x89", "\xc3\xa9")); /* E and e acute: bytes differ */
    CHECK(ofm_text_ends_nocase("walk.C3D", ".c3d"));
    CHECK(ofm_text_ends_nocase("walk.Ofm.c3d", ".ofm.c3d"));
    CHECK(ofm_text_ends_nocase(".c3d", ".c3d"));
    CHECK(!ofm_text_ends_nocase("c3d", ".c3d"));
    CHECK(!ofm_text_ends_nocase("walk.c3dx", ".c3d"));
    CHECK(ofm_text_ends_nocase("x", ""));
    return test_finish();
}
