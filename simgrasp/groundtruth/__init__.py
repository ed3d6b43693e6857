"""Ground-truth grasps from object meshes: antipodal and plate candidates in the object
frame, their camera-frame rectangles for a scene, and the on-disk cache of candidates.

Privileged: only the oracle, the dataset generator and the evaluation read it.
"""
