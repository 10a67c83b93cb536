/* flowopt.c — settings options for validate/batch (see flowopt.h). */
#include "cli/flowopt.h"

#include <string.h>

void flow_settings_begin(flow_settings *fs)
{
    fs->file = NULL;
    ofm_settings_init(&fs->flags);
}

int flow_settings_arg(flow_settings *fs, int argc, char **argv, int *i,
                      ofm_error *err)
{
    const char *a = argv[*i];
    if (strcmp(a, "--settings") == 0) {
        if (*i + 1 >= argc) {
            ofm_error_set(err, OFM_EUSAGE, "--settings needs a FILE");
            return -1;
        }
        fs->file = argv[++*i];
        return 1;
    }
    if (strcmp(a, "--set") == 0) {
        if (*i + 1 >= argc) {
            ofm_error_set(err, OFM_EUSAGE, "--set needs NAME=VALUE");
            return -1;
        }
        const char *kv = argv[++*i];
        const char *eq = strchr(kv, '=');
        char name[64];
        if (!eq || eq == kv || (size_t)(eq - kv) >= sizeof name) {
            ofm_error_set(err, OFM_EUSAGE, "--set '%s': expected NAME=VALUE", kv);
            return -1;
        }
        memcpy(name, kv, (size_t)(eq - kv));
        name[eq - kv] = '\0';
        if (ofm_settings_set(&fs->flags, name, eq + 1, err) != OFM_OK)
            return -1;
        return 1;
    }
    return 0;
}

int flow_settings_end(const flow_settings *fs, ofm_settings *out,
                      ofm_error *err)
{
    ofm_settings_init(out);
    if (fs->file && ofm_settings_load(fs->file, out, err) != OFM_OK)
        return err ? err->code : OFM_EFORMAT;
    ofm_settings_merge(out, &fs->flags);
    return OFM_OK;
}

void flow_settings_usage(FILE *f)
{
    fputs("settings (precedence: --set > --settings file > the static trial's\n"
          "C3D PROCESSING group):\n"
          "  --settings FILE     openOFM settings.yml (subject_params, processing)\n"
          "  --set NAME=VALUE    one PROCESSING value, e.g. RHindFootFlat=1,\n"
          "                      MarkerDiameter=14 (repeatable)\n",
          f);
}
