# afeis recognizer --config deploy/config/recognizer-camera.yaml
# The vehicle computer's camera. BlueROV2 sends H.264 over RTP to UDP 5600;
# a USB camera is v4l2:/dev/video0. A camera that drops is reopened with
# backoff (0.5 s doubling to 8 s).
id: camera-1
camera: bluerov:5600
# segmentation: deploy/config/glove.yaml   # afeis calibrate --image IMG --out ...
width: 640
height: 480
fps: 30
# The vehicle's photos: this is the vehicle's own camera, so SNAPSHOT's
# photo is its next frame, saved as DIR/<vehicle>-<number>.jpg
# (--snapshot-dir DIR; default "", none). A photo without a frame within
# 2 s (the stream dropped) is logged as a warning.
# snapshot_dir: /var/lib/afeis/photos   # made at start; not writable: a usage error
# snapshot_vehicles: "*"     # ids separated by commas, or * for every vehicle
# Previews (camera/preview) go up the tether: at most preview_fps JPEGs a
# second, each at most preview_max_bytes (24000 bytes at 4 a second is
# about 0.8 Mbit/s). 0: none (--preview-fps 0).
preview_fps: 4               # 0-30
preview_width: 320           # [px], 80-1280
preview_max_bytes: 24000     # [bytes], 2000-65536
