/* cli_opt.c — the getopt_long loop shared by every command (cli_opt.h). */
#include "cli/cli_opt.h"

#include "cli/cli.h"
#include "cli/cli_common.h"

#include "ofm/error.h"
#include "util/text.h"

/* getopt_long: glibc declares it in <getopt.h> whatever the feature macros;
 * MinGW-w64 has the same header. */
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

/* getopt_long's val for a table row: OPT_BASE + its index in the merged
 * table; above every char a short option can be. */
enum { OPT_BASE = 0x10000, VAL_HELP = 0x8001, VAL_VERSION = 0x8002 };

#define MAX_OPTS 96

typedef struct merged {
    const cli_opt *row[MAX_OPTS];
    size_t n;
} merged;

void cli_print_version(void)
{
    printf("ofm %s\n", OFM_VERSION_STRING);
}

/* A value that reads as a model version (1.0, 1.1, 2.0, both): after
 * --version it is the model's, not a request for the program's version. */
static int looks_like_model(const char *s)
{
    if (!s)
        return 0;
    if (ofm_text_eq_nocase(s, "both"))
        return 1;
    if (!(*s >= '0' && *s <= '9'))
        return 0;
    while (*s >= '0' && *s <= '9')
        s++;
    if (*s == '.') {
        s++;
        if (!(*s >= '0' && *s <= '9'))
            return 0;
        while (*s >= '0' && *s <= '9')
            s++;
    }
    return *s == '\0';
}

/* The row named name, or NULL. */
static const cli_opt *find_long(const merged *m, const char *name)
{
    for (size_t i = 0; i < m->n; i++)
        if (m->row[i]->name && strcmp(m->row[i]->name, name) == 0)
            return m->row[i];
    return NULL;
}

/* How many long names start with the word of arg ("--xy" or "--xy=v"). */
static int prefix_matches(const merged *m, const char *arg)
{
    if (strncmp(arg, "--", 2) != 0)
        return 0;
    arg += 2;
    size_t n = strcspn(arg, "=");
    int k = 0;
    for (size_t i = 0; i < m->n; i++)
        if (m->row[i]->name && strncmp(m->row[i]->name, arg, n) == 0)
            k++;
    return k;
}

/* Hand one option to its owner: the settings flags or the command. */
static int dispatch(cli_cmd *c, cli_settings_state *st, const cli_opt *o,
                    const char *typed, const char *value)
{
    if (o->arg == CLI_VALUE && (!value || !*value))
        return cli_fail(c->name, OFM_EUSAGE, "%s needs a value", typed);
    if (o->id >= CLI_SETTINGS_ID) {
        ofm_error err;
        ofm_error_clear(&err);
        const char *file = NULL;
        if (cli_settings_option(st, c->name, o->id, typed, value, &file, &err) != OFM_OK)
            return cli_fail(c->name, err.code ? err.code : OFM_EUSAGE, "%s", err.msg);
        if (file && c->ninputs < CLI_MAX_INPUTS)
            c->inputs[c->ninputs++] = file;
        return 0;
    }
    return c->on_option ? c->on_option(c->ctx, o->id, typed, value) : 0;
}

int cli_parse(cli_cmd *c, int argc, char **argv)
{
    merged m;
    m.n = 0;
    c->ninputs = 0;
    for (size_t i = 0; i < c->nopts && m.n < MAX_OPTS; i++)
        m.row[m.n++] = &c->opts[i];
    if (c->settings)
        for (size_t i = 0; i < cli_settings_nopts && m.n < MAX_OPTS; i++)
            m.row[m.n++] = &cli_settings_opts[i];

    struct option longs[MAX_OPTS + 3];
    char shorts[3 * MAX_OPTS + 4];
    size_t nl = 0, ns = 0;
    shorts[ns++] = ':'; /* a missing value returns ':', not '?' */
    shorts[ns++] = 'h';
    for (size_t i = 0; i < m.n; i++) {
        const cli_opt *o = m.row[i];
        if (o->name) {
            longs[nl].name = o->name;
            longs[nl].has_arg = o->arg == CLI_VALUE      ? required_argument
                                : o->arg == CLI_OPTIONAL ? optional_argument
                                                         : no_argument;
            longs[nl].flag = NULL;
            longs[nl].val = OPT_BASE + (int)i;
            nl++;
        }
        if (o->short_name) {
            shorts[ns++] = o->short_name;
            if (o->arg == CLI_VALUE)
                shorts[ns++] = ':';
        }
    }
    shorts[ns] = '\0';
    longs[nl++] = (struct option){"help", no_argument, NULL, VAL_HELP};
    longs[nl++] = (struct option){"version", optional_argument, NULL, VAL_VERSION};
    longs[nl] = (struct option){NULL, 0, NULL, 0};

    cli_settings_state st;
    cli_settings_state_init(&st);
    const cli_opt *model = find_long(&m, "model");
    int rc = 0;
    opterr = 0;
    optind = 0; /* glibc and MinGW: start over (c3d sub-commands parse again) */
    for (;;) {
        int k = getopt_long(argc, argv, shorts, longs, NULL);
        if (k == -1)
            break;
        const char *here = optind - 1 < argc && optind >= 1 ? argv[optind - 1] : "";
        if (k == 'h' || k == VAL_HELP) {
            if (c->usage)
                c->usage(stdout);
            return 0;
        }
        if (k == VAL_VERSION) {
            const char *v = optarg;
            if (!v && optind < argc && looks_like_model(argv[optind]))
                v = argv[optind++];
            if (!v || !model) {
                cli_print_version();
                return 0;
            }
            if ((rc = dispatch(c, &st, model, "--version", v)))
                return rc;
            continue;
        }
        /* a value given to a flag ("--json=1"): glibc says '?' (below), the
         * BSD getopt_long of MinGW says ':' */
        int flag_valued = k == ':' && strncmp(here, "--", 2) == 0 &&
                          strchr(here, '=') && (optopt >= OPT_BASE || optopt == VAL_HELP);
        if (flag_valued)
            return cli_fail(c->name, OFM_EUSAGE, "%.*s takes no value; see ofm %s --help",
                            (int)strcspn(here, "="), here, c->name);
        if (k == ':') {
            char name[4] = {'-', (char)optopt, 0, 0};
            return cli_fail(c->name, OFM_EUSAGE, "%s needs a value; see ofm %s --help",
                            optopt >= OPT_BASE || optopt == 0 ? here : name, c->name);
        }
        if (k == '?') {
            if (optopt >= OPT_BASE || optopt == VAL_HELP)
                return cli_fail(c->name, OFM_EUSAGE, "%.*s takes no value; see ofm %s "
                                "--help", (int)strcspn(here, "="), here, c->name);
            if (optopt)
                return cli_fail(c->name, OFM_EUSAGE, "unknown option '-%c'; see ofm %s "
                                "--help", optopt, c->name);
            if (prefix_matches(&m, here) > 1)
                return cli_fail(c->name, OFM_EUSAGE, "ambiguous option '%s'; see ofm %s "
                                "--help", here, c->name);
            return cli_fail(c->name, OFM_EUSAGE, "unknown option '%s'; see ofm %s --help",
                            here, c->name);
        }
        const cli_opt *o = NULL;
        char typed[80];
        if (k >= OPT_BASE && (size_t)(k - OPT_BASE) < m.n) {
            o = m.row[k - OPT_BASE];
            snprintf(typed, sizeof typed, "--%s", o->name);
        } else {
            for (size_t i = 0; i < m.n && !o; i++)
                if (m.row[i]->short_name == k)
                    o = m.row[i];
            snprintf(typed, sizeof typed, "-%c", k);
        }
        if (!o)
            return cli_fail(c->name, OFM_EUSAGE, "unknown option '%s'", here);
        if ((rc = dispatch(c, &st, o, typed, o->arg != CLI_FLAG ? optarg : NULL)))
            return rc;
    }
    for (int i = optind; i < argc; i++)
        if (c->on_operand && (rc = c->on_operand(c->ctx, argv[i])))
            return rc;
        else if (!c->on_operand)
            return cli_fail(c->name, OFM_EUSAGE, "unexpected argument '%s'; see ofm %s "
                            "--help", argv[i], c->name);
    if (c->settings)
        cli_settings_resolve(&st, c->settings);
    return -1;
}
