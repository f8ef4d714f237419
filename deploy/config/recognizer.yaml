# afeis recognizer --config deploy/config/recognizer.yaml
# The all-in-one set's camera: the synthetic diver performing the paper's
# worked example. Paths are relative to the project root (where afeis launch
# and afeis demo run). Every key is optional; flags on the command line win.
id: camera-1                 # source_id on gesture/frames
camera: synthetic:recognition/synth/scripts/paper_worked_example.script
                             # v4l2:/dev/video0, file:PATH, rtsp://..., gst:PIPELINE,
                             # bluerov:5600, folder:DIR, synthetic:SCRIPT
# model: models/gestures.afm # default: the shipped model ($AFEIS_MODEL overrides)
# left_model: left.afm       # the left hand too (afeis train --mirror makes one; a right-hand
                             # model here runs on the mirror image): every frame goes to both
                             # models, the more confident answer wins and gesture/frames says
                             # which hand. Default none: the right hand only (--left-model)
# reject_threshold: 0.8      # a hand whose best gesture is less probable is unknown (0-1);
                             # default: the model file's (afeis train chooses it; the shipped
                             # model's 0.95). afeis trials runs 0.8 (docs/field-trials.md)
# segmentation: glove.yaml   # afeis calibrate writes one for your glove
width: 640                   # [px]
height: 480                  # [px]
fps: 30                      # frames per second
realtime: true               # frames at fps in wall-clock time, as a camera
loop: false                  # start a script or file over at its end
seed: 1                      # the synthetic scene
top_k: 5                     # classes reported per frame
wait_for: interpreter        # a script starts once the interpreter reads gesture/frames and
                             # gesture/vocabulary (services separated by commas: interpreter,
                             # vehicle, console, record; default none)
# wait_for_readers: 0        # and once this many readers of gesture/frames are matched;
                             # with either, once every reader of gesture/vocabulary has it
lead_in_s: 1.0               # and after this lead-in [s]
exit_at_end: false           # stay up (idle) when the script or file ends
# Photos: the vehicles' SNAPSHOTs (vehicle/snapshots). For each photo a
# vehicle takes, the next camera frame, whole, is saved as
# DIR/<vehicle>-<number, 4 digits>.jpg; a photo without a frame within 2 s
# is a warning. The folder is made at start (not writable: a usage error).
# snapshot_dir: photos       # default "": no photos (--snapshot-dir DIR)
# snapshot_vehicles: "*"     # ids separated by commas, or * for every vehicle
# Previews (camera/preview): for a person topside, the frame reduced, the
# glove's mask tinted and the hand's box drawn, as a JPEG. The frames between
# two previews are skipped; a preview that does not fit even at JPEG quality
# 20 is skipped with a warning.
preview_fps: 4               # previews per second at most, 0-30; 0: none, no writer (--preview-fps N)
preview_width: 320           # [px] the frame is reduced to, 80-1280, aspect kept (never enlarged)
preview_max_bytes: 24000     # largest JPEG, 2000-65536 [bytes]; quality 75 steps down to 20 to fit
