/*
 * clip.c - loading a skeleton and a motion from ASF + AMC or from one BVH
 * file (clip.h).
 */
#include "amcik/clip.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"
#include "amcik/io.h"

#include <stdlib.h>
#include <string.h>
#include <strings.h>

int amcik_format_of_path(const char *path)
{
    const char *dot = strrchr(path, '.');
    if (!dot || strchr(dot, '/'))
        return AMCIK_FORMAT_NONE;
    if (strcasecmp(dot, ".amc") == 0)
        return AMCIK_FORMAT_AMC;
    if (strcasecmp(dot, ".bvh") == 0)
        return AMCIK_FORMAT_BVH;
    if (strcasecmp(dot, ".asf") == 0)
        return AMCIK_FORMAT_ASF;
    return AMCIK_FORMAT_NONE;
}

int amcik_text_is_bvh(const char *text, size_t len)
{
    size_t i = len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;
    while (i < len && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r' || text[i] == '\n'))
        i++;
    return len - i >= 9 && strncasecmp(text + i, "hierarchy", 9) == 0 &&
           (len - i == 9 || strchr(" \t\r\n", text[i + 9]));
}

int amcik_clip_parse_with(amcik_skeleton *sk, amcik_motion *m, const char *skeleton_path,
                          char *text, size_t len, const char *motion_path, int *format,
                          const amcik_amc_read_options *opt, amcik_error *err)
{
    return amcik_clip_parse_text(sk, m, skeleton_path, text, len, 0, motion_path, format, opt,
                                 err);
}

int amcik_clip_parse_text(amcik_skeleton *sk, amcik_motion *m, const char *skeleton_path,
                          char *text, size_t len, size_t text_map, const char *motion_path,
                          int *format, const amcik_amc_read_options *opt, amcik_error *err)
{
    static const amcik_amc_read_options none = {0};
    if (!opt)
        opt = &none;
    amcik_skeleton_init(sk);
    amcik_motion_init(m);
    int bvh = amcik_text_is_bvh(text, len) || amcik_format_of_path(motion_path) == AMCIK_FORMAT_BVH;
    if (format)
        *format = bvh ? AMCIK_FORMAT_BVH : AMCIK_FORMAT_AMC;
    if (bvh && skeleton_path) {
        amcik_read_free(text, text_map);
        return amcik_fail(err, AMCIK_E_ARG, motion_path, 0, 0,
                          "a BVH file carries its skeleton: no ASF skeleton goes with it");
    }
    if (!bvh && !skeleton_path) {
        amcik_read_free(text, text_map);
        return amcik_fail(err, AMCIK_E_ARG, motion_path, 0, 0,
                          "an AMC motion needs its ASF skeleton");
    }
    if (bvh)
        return amcik_bvh_parse_text(sk, m, text, len, text_map, motion_path, opt, err);
    int rc = amcik_asf_load(sk, skeleton_path, opt->warn, opt->warn_ctx, err);
    if (rc) {
        amcik_read_free(text, text_map);
        return rc;
    }
    rc = amcik_amc_parse_text(m, sk, text, len, text_map, motion_path, opt, err);
    if (rc)
        amcik_skeleton_release(sk);
    return rc;
}

int amcik_clip_load_with(amcik_skeleton *sk, amcik_motion *m, const char *skeleton_path,
                         const char *motion_path, int *format, const amcik_amc_read_options *opt,
                         amcik_error *err)
{
    amcik_skeleton_init(sk);
    amcik_motion_init(m);
    char *text;
    size_t len, map;
    int rc = amcik_read_file_big(motion_path, &text, &len, &map, err);
    if (rc)
        return rc;
    return amcik_clip_parse_text(sk, m, skeleton_path, text, len, map, motion_path, format, opt,
                                 err);
}

int amcik_clip_load(amcik_skeleton *sk, amcik_motion *m, const char *skeleton_path,
                    const char *motion_path, int *format, amcik_warn_fn warn, void *warn_ctx,
                    amcik_error *err)
{
    amcik_amc_read_options o = {warn, warn_ctx, 0, NULL, 0};
    return amcik_clip_load_with(sk, m, skeleton_path, motion_path, format, &o, err);
}

int amcik_clip_write(const amcik_motion *m, const amcik_skeleton *sk, FILE *out, int precision,
                     amcik_error *err)
{
    if (m->format != AMCIK_MOTION_BVH)
        return amcik_amc_write(m, sk, out, precision, err);
    amcik_bvh_options o = {.precision = precision};
    return amcik_bvh_write(m, sk, out, &o, err);
}
