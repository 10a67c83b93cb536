/*
 * test_report.c — `ofm report`: one self-contained HTML page with every
 * panel, the tables and the band, rendered by headless Chromium when it is
 * installed (Debian package chromium) and checked to be not blank.
 *
 * The demo trial (v1.0, 330 frames at 100 Hz) gets foot strikes by hand:
 * Right at 5, 115, 225 (foot off 71, 181, 291), Left at 80, 190, 300 (foot
 * off 146, 256) — the left cycles start 20 frames later in the synthetic
 * motion than the right ones, so the two sides' curves differ and both
 * colours must show. A band built from the same trial lies under the
 * curves. The screenshot (1200 x 1800 px: header and panel grid) must have
 * ink, red, green and the grey band.
 */
#include "ofm/c3d.h"
#include "ofm/report.h"
#include "platform/platform.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int add_events(ofm_c3d *c, ofm_error *err)
{
    static const int fr[10] = {5, 115, 225, 71, 181, 291, 80, 190, 300, 146};
    const char *ctx[11], *lab[11];
    float times[22];
    size_t n = 0;
    for (int i = 0; i < 11; i++) {
        int f = i < 10 ? fr[i] : 256;
        ctx[n] = i < 6 ? "Right" : "Left";
        lab[n] = (i < 6 ? i >= 3 : i >= 9) ? "Foot Off" : "Foot Strike";
        times[2 * n] = 0.0f;
        times[2 * n + 1] = (float)((f - 1) / 100.0);
        n++;
    }
    if (test_set_events(c, n, ctx, lab, times, err))
        return -1;
    const char *subj[1] = {"Synthetic Subject"};
    return ofm_c3d_set_strings(c, "SUBJECTS", "NAMES", 1, subj, err) ? -1 : 0;
}

static int on_path(const char *prog)
{
    char path[4096];
    return plat_find_program(prog, path, sizeof path);
}

int main(void)
{
    const char *cli = getenv("OFM_CLI");
    const char *src = getenv("OFM_SOURCE_DIR");
    if (!cli || !src)
        test_skip("OFM_CLI / OFM_SOURCE_DIR not set");
    const char *tmp = test_tmpdir();
    char cmd[8192], path[1024], walk[1024], band[1024], html[1024], sink[1024];
    char demo[1024], r11[1024];
    snprintf(sink, sizeof sink, "%s/sink.txt", tmp); /* output not looked at */
    snprintf(demo, sizeof demo, "%s/demo", tmp);
    /* the OFM alone (the demo's default also has Plug-in Gait's rows:
     * tests/cli_demo.sh), so that its report is the OFM's five sections */
    const char *demo_argv[] = {"ofm", "demo", demo, "--pig", "off", NULL};
    CHECK_MSG(test_run_cli(demo_argv, sink, NULL) == 0, "ofm demo %s", demo);

    ofm_error err;
    ofm_c3d *c = NULL;
    snprintf(path, sizeof path, "%s/demo/dynamic-v1.0.c3d", tmp);
    CHECK(ofm_c3d_read(path, &c, &err) == 0);
    if (!c)
        return test_finish();
    CHECK(add_events(c, &err) == 0);
    snprintf(walk, sizeof walk, "%s/walk01.c3d", tmp);
    CHECK(ofm_c3d_write(c, walk, &err) == 0);
    ofm_c3d_free(c);
    /* the v1.1 output with the same events, for the version check */
    c = NULL;
    snprintf(path, sizeof path, "%s/demo/dynamic-v1.1.c3d", tmp);
    CHECK(ofm_c3d_read(path, &c, &err) == 0);
    if (c) {
        CHECK(add_events(c, &err) == 0);
        snprintf(path, sizeof path, "%s/walk11.c3d", tmp);
        CHECK(ofm_c3d_write(c, path, &err) == 0);
        ofm_c3d_free(c);
    }

    snprintf(band, sizeof band, "%s/band.csv", tmp);
    const char *norms_argv[] = {"ofm", "norms", "build", walk, "-o", band, NULL};
    CHECK_MSG(test_run_cli(norms_argv, NULL, sink) == 0, "ofm norms build %s", walk);
    snprintf(html, sizeof html, "%s/report.html", tmp);
    const char *report_argv[] = {"ofm", "report", walk, "-o", html, "--norms", band,
                                 "--title", "Test <report>", NULL};
    CHECK_MSG(test_run_cli(report_argv, NULL, NULL) == 0, "ofm report %s -o %s", walk, html);

    char *text = test_read_file(html, NULL);
    CHECK(text != NULL);
    if (!text)
        return test_finish();
    const char *ids[32];
    size_t n = ofm_report_panel_ids(ids, 32);
    CHECK(n == 16);
    for (size_t i = 0; i < n; i++) {
        char want[96];
        snprintf(want, sizeof want, "id=\"%s\"", ids[i]);
        CHECK_MSG(strstr(text, want) != NULL, "no panel %s", ids[i]);
    }
    /* self-contained: no script, no link, no fetched resource */
    CHECK(!strstr(text, "<script") && !strstr(text, "<link") &&
          !strstr(text, " src=") && !strstr(text, "url(") &&
          !strstr(text, "@import") && !strstr(text, "href="));
    CHECK(strstr(text, "<h1>Test &lt;report&gt;</h1>") != NULL);
    CHECK(strstr(text, "Synthetic Subject") != NULL);
    CHECK(strstr(text, "walk01.c3d") != NULL);
    CHECK(strstr(text, "Oxford Foot Model v1.0") != NULL);
    CHECK(strstr(text, "id=\"discrete\"") && strstr(text, "id=\"quality\"") &&
          strstr(text, "id=\"model\""));
    CHECK(strstr(text, "Dorsi(+)/Plantar") && strstr(text, "Inv(+)/Eve"));
    CHECK(strstr(text, "Cadence (steps/min)") != NULL);
    CHECK(strstr(text, "break-after:page") != NULL);      /* print CSS */
    /* the band is drawn: grey polygons under 16 panels */
    size_t grey = 0;
    for (const char *p = text; (p = strstr(p, "fill=\"#9a9a9a\"")); p++)
        grey++;
    CHECK_MSG(grey >= 16, "%zu band polygons", grey);
    free(text);

    /* a v1.0 band under v1.1 trials: refused, or drawn with a warning */
    snprintf(path, sizeof path, "%s/walk11.c3d", tmp);
    snprintf(r11, sizeof r11, "%s/r11.html", tmp);
    const char *r11_argv[] = {"ofm", "report", path, "-o", r11, "--norms", band, NULL, NULL};
    CHECK(test_run_cli(r11_argv, NULL, sink) == 2);
    CHECK(!test_exists(r11));
    r11_argv[7] = "--allow-version-mismatch";
    CHECK(test_run_cli(r11_argv, NULL, sink) == 0);
    text = test_read_file(r11, NULL);
    CHECK(text && strstr(text, "class=\"warn\"") &&
          strstr(text, "is of model v1.0, the trials are v1.1"));
    free(text);

    /* Plug-in Gait's rows above the foot's when the trial has PiG
     * channels: the Default pair processed with --pig on (14 mm, as
     * Vicon), its events detected from the markers */
    if (test_shared_dir()) {
        char st[1100], dy[1100], pig[1100], pigh[1100], pigc[1100];
        snprintf(st, sizeof st, "%s", test_shared_path("data/openofm/Default/static.c3d"));
        snprintf(dy, sizeof dy, "%s", test_shared_path("data/openofm/Default/dynamic.c3d"));
        snprintf(pig, sizeof pig, "%s/pig.c3d", tmp);
        snprintf(pigh, sizeof pigh, "%s/pig.html", tmp);
        snprintf(pigc, sizeof pigc, "%s/pig_discrete.csv", tmp);
        const char *p_argv[] = {"ofm", "process", "--static", st, "--dynamic", dy, "--pig",
                                "on", "--pig-marker-diameter", "14", "-o", pig, NULL};
        CHECK_MSG(test_run_cli(p_argv, sink, sink) == 0, "ofm process ... --pig on -o %s", pig);
        const char *r_argv[] = {"ofm", "report", pig, "-o", pigh, NULL};
        CHECK_MSG(test_run_cli(r_argv, sink, sink) == 0, "ofm report %s -o %s", pig, pigh);
        text = test_read_file(pigh, NULL);
        static const char *const rows[] = {"PelvisAngles", "HipAngles", "KneeAngles",
                                           "AnkleAngles"};
        static const char *const planes[] = {"sagittal", "coronal", "transverse"};
        for (size_t r = 0; text && r < 4; r++)
            for (size_t c = 0; c < 3; c++) {
                char want[96];
                snprintf(want, sizeof want, "id=\"panel-%s-%s\"", rows[r], planes[c]);
                CHECK_MSG(strstr(text, want) != NULL, "no panel %s", want);
            }
        const char *pelvis = text ? strstr(text, "id=\"panel-PelvisAngles-sagittal\"") : NULL;
        const char *foot = text ? strstr(text, "id=\"panel-TIBA-sagittal\"") : NULL;
        CHECK_MSG(pelvis && foot && pelvis < foot, "the PiG rows are not above the foot's");
        CHECK(text && strstr(text, "id=\"panel-FootProgressAngles-transverse\"") &&
              strstr(text, "Plug-in Gait lower body") && strstr(text, "id=\"pig-discrete\"") &&
              strstr(text, "Peak knee flexion in swing") &&
              strstr(text, "Peak ankle dorsiflexion in stance") &&
              strstr(text, "Flex(+)/Ext") && strstr(text, "Var(+)/Valg"));
        /* peak knee flexion in swing of a walk: 40-75 degrees (clinical
         * knowledge, not this program's output) */
        const char *pk = text ? strstr(text, "Peak knee flexion in swing") : NULL;
        const char *td = pk ? strstr(pk, "<td>") : NULL;
        double knee = td ? strtod(td + 4, NULL) : NAN;
        CHECK_MSG(knee > 40 && knee < 75, "peak knee flexion in swing %g", knee);
        free(text);
        /* cycles and norms take them too */
        const char *c_argv[] = {"ofm", "cycles", pig, "--discrete", pigc, NULL};
        CHECK_MSG(test_run_cli(c_argv, sink, sink) == 0, "ofm cycles %s --discrete %s", pig,
                  pigc);
        text = test_read_file(pigc, NULL);
        CHECK(text && strstr(text, ",Left,1,KneeAngles,X,swing_max,") &&
              strstr(text, ",Right,1,FootProgressAngles,Z,") &&
              strstr(text, ",Left,1,HFTBA,X,"));
        free(text);
        /* the demo walk (no PiG): no PiG rows */
        text = test_read_file(html, NULL);
        CHECK(text && !strstr(text, "panel-KneeAngles") && !strstr(text, "pig-discrete") &&
              !strstr(text, "Plug-in Gait lower body"));
        CHECK(text && !strstr(text, "panel-KneeMoment") && !strstr(text, "kinetic-discrete"));
        free(text);
    }

    /* ofm batch --report: one report.html per session beside its outputs */
    char lab[1024], from[1024], out[1024];
    snprintf(lab, sizeof lab, "%s/lab", tmp);
    snprintf(path, sizeof path, "%s/lab/s1", tmp);
    CHECK_MSG(plat_mkdir_p(path) == 0, "mkdir %s", path);
    snprintf(from, sizeof from, "%s/demo/static.c3d", tmp);
    snprintf(path, sizeof path, "%s/lab/s1/static.c3d", tmp);
    CHECK_MSG(test_copy_file(from, path) == 0, "copy %s", from);
    snprintf(from, sizeof from, "%s/demo/dynamic.c3d", tmp);
    snprintf(path, sizeof path, "%s/lab/s1/walk01.c3d", tmp);
    CHECK_MSG(test_copy_file(from, path) == 0, "copy %s", from);
    snprintf(out, sizeof out, "%s/batch.out", tmp);
    const char *batch_argv[] = {"ofm", "batch", lab, "--report", "-q", "-j", "1", NULL};
    CHECK_MSG(test_run_cli(batch_argv, out, out) == 0, "ofm batch %s --report > %s 2>&1",
              lab, out);
    snprintf(path, sizeof path, "%s/lab/s1/report.html", tmp);
    text = test_read_file(path, NULL);
    CHECK_MSG(text && strstr(text, "id=\"panel-FFHFA-coronal\"") &&
                  strstr(text, "walk01.ofm.c3d"),
              "no session report %s", path);
    free(text);
    snprintf(path, sizeof path, "%s/batch.out", tmp);
    text = test_read_file(path, NULL);
    CHECK(text && strstr(text, "  report  ") && strstr(text, "(1 trial)"));
    free(text);

    /* rendered by headless Chromium */
    const char *chrome = on_path("chromium") ? "chromium"
                         : on_path("chromium-browser") ? "chromium-browser"
                                                       : NULL;
    if (!chrome) {
        printf("chromium not found: the rendering check is skipped (Debian "
               "package chromium)\n");
        return test_finish();
    }
    /* env -C TMP HOME=TMP timeout 120 chromium ...: Chromium's profile
     * in the temporary folder, and a bound on its time */
    char envp[4096], home[1100], shot[1100], url[1100], script[1100];
    if (!plat_find_program("env", envp, sizeof envp)) {
        printf("env not found: the rendering check is skipped (coreutils)\n");
        return test_finish();
    }
    snprintf(path, sizeof path, "%s/report.png", tmp);
    snprintf(home, sizeof home, "HOME=%s", tmp);
    snprintf(shot, sizeof shot, "--screenshot=%s", path);
    snprintf(url, sizeof url, "file://%s", html);
    const char *shot_argv[] = {"env", "-C", tmp, home, "timeout", "120", chrome,
                               "--headless", "--no-sandbox", "--disable-gpu",
                               "--hide-scrollbars", shot, "--window-size=1200,1800",
                               url, NULL};
    double t0 = plat_now();
    int rc = test_run(envp, shot_argv, sink, sink);
    printf("chromium screenshot: %.1f s\n", plat_now() - t0);
    CHECK_MSG(rc == 0 && test_exists(path), "%s %s -> %d", chrome, shot, rc);
    snprintf(script, sizeof script, "%s/tests/png_ink.py", src);
    snprintf(cmd, sizeof cmd, "%s/ink.txt", tmp);
    const char *ink_argv[] = {"python3", script, path, NULL};
    rc = test_run("/usr/bin/python3", ink_argv, cmd, NULL);
    CHECK_MSG(rc == 0, "/usr/bin/python3 %s %s > %s -> %d", script, path, cmd, rc);
    text = test_read_file(cmd, NULL);
    long w = 0, h = 0, ink = 0, red = 0, green = 0, gr = 0;
    CHECK(text && sscanf(text, "%ld %ld %ld %ld %ld %ld", &w, &h, &ink, &red,
                         &green, &gr) == 6);
    free(text);
    printf("screenshot %ldx%ld: %ld non-white, %ld red, %ld green, %ld grey "
           "pixels\n", w, h, ink, red, green, gr);
    CHECK(w == 1200 && h == 1800);
    CHECK_MSG(ink > w * h / 50, "blank page? %ld non-white pixels", ink);
    CHECK_MSG(red > 2000 && green > 2000, "curves missing: red %ld green %ld",
              red, green);
    CHECK_MSG(gr > 20000, "band missing: %ld grey pixels", gr);

    /* printed to PDF: one page per section (header, kinematics, discrete,
     * quality, model) */
    snprintf(path, sizeof path, "%s/report.pdf", tmp);
    snprintf(shot, sizeof shot, "--print-to-pdf=%s", path);
    const char *pdf_argv[] = {"env", "-C", tmp, home, "timeout", "120", chrome,
                              "--headless", "--no-sandbox", "--disable-gpu",
                              "--no-pdf-header-footer", shot, url, NULL};
    t0 = plat_now();
    rc = test_run(envp, pdf_argv, sink, sink);
    printf("chromium print to PDF: %.1f s\n", plat_now() - t0);
    size_t len = 0;
    text = rc == 0 ? test_read_file(path, &len) : NULL;
    CHECK_MSG(text != NULL, "%s %s -> %d", chrome, shot, rc);
    size_t pages = 0;
    for (size_t i = 0; text && i + 11 < len; i++)
        if (memcmp(text + i, "/Type /Page", 11) == 0 && text[i + 11] != 's')
            pages++;
    free(text);
    printf("PDF pages: %zu\n", pages);
    CHECK_MSG(pages == 5, "%zu PDF pages, expected one per section (5)", pages);
    return test_finish();
}
