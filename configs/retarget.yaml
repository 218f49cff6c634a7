# retarget.yaml - the `retarget` section: map a motion onto another subject's
# skeleton, keeping the feet and hands where they matter.  Written for the
# CMU 31-bone skeleton; the target is the shorter CMU subject-md from the
# shared data folder (a retargeting pair), adjust `to` for your files.

version: 1

retarget:
  to: ../../shared/mocap/cmu/subject-md/md.asf   # relative to this file's folder
  map: {}                    # source bone: target bone, where names differ (none in CMU)
  root_scale: auto           # auto or a number > 0
  follow: [lfoot, rfoot, lhand, rhand]           # bones whose paths the retarget follows;
                                                 # the default is these four
  contacts:                  # foot contacts, found from the source motion
    feet: [ltoes, rtoes]     # the default
    floor: auto              # auto or a height
    height: auto             # auto or > 0: how close to the floor counts as contact
    speed: auto              # auto or > 0: how slow counts as standing
    min_frames: 4            # the fewest frames a contact lasts
