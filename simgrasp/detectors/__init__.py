"""The learned grasp detectors: one folder per model family on a shared skeleton.

- :mod:`.common` — what every family uses: the network input (RGB / RGD), the checkpoint
  file, the training images and the held-out evaluation (the rectangle metric's tables).
- :mod:`.oriented_anchor` — the paper's oriented anchor box detector.
- :mod:`.ggcnn` — GG-CNN, a generative per-pixel family, entered through entry points.
"""
