/*
 * fk_print.c - an example of libamcik: load a clip (ASF + AMC, or one BVH
 * file), pose every frame and print where one bone ends, as the CSV that
 * `amcik fk --bones BONE` prints.
 *
 *   cc -o fk_print fk_print.c $(pkg-config --cflags --libs amcik)
 *   ./fk_print SKEL.asf MOTION.amc BONE
 *   ./fk_print CLIP.bvh BONE
 *
 * Every library call returns AMCIK_OK or an error code and fills an
 * amcik_error with the file, line, column and message; nothing in the
 * library prints or exits.
 */
#include <amcik/clip.h>
#include <amcik/fk.h>

#include <stdio.h>

int main(int argc, char **argv)
{
    if (argc != 3 && argc != 4) {
        fprintf(stderr, "usage: %s SKEL.asf MOTION.amc BONE | %s CLIP.bvh BONE\n", argv[0], argv[0]);
        return 2;
    }
    const char *skel = argc == 4 ? argv[1] : NULL, *motion = argv[argc - 2], *name = argv[argc - 1];
    amcik_skeleton sk;
    amcik_motion m;
    amcik_pose pose;
    amcik_error err;
    char msg[512];
    amcik_error_clear(&err);
    if (amcik_clip_load(&sk, &m, skel, motion, NULL, NULL, NULL, &err) != AMCIK_OK) {
        amcik_error_format(&err, msg, sizeof msg);
        fprintf(stderr, "fk_print: %s\n", msg);
        return 3;
    }
    int bone = amcik_skeleton_find_bone(&sk, name);
    int rc = 0;
    if (bone < 0) {
        fprintf(stderr, "fk_print: no bone '%s'\n", name);
        rc = 2;
    } else if (amcik_pose_init(&pose, &sk, &err) != AMCIK_OK) {
        fprintf(stderr, "fk_print: %s\n", err.msg);
        rc = 4;
    } else {
        printf("frame,bone,x,y,z\n");
        for (long f = 0; f < m.n_frames; f++) {
            amcik_fk(&sk, amcik_motion_frame(&m, f), amcik_motion_angle_scale(&m), &pose);
            const double *e = pose.end + 3 * bone;
            printf("%ld,%s,%.10g,%.10g,%.10g\n", m.frame_number[f], name, e[0] + 0.0, e[1] + 0.0,
                   e[2] + 0.0);
        }
        amcik_pose_release(&pose);
    }
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    return rc;
}
