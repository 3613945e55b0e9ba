"""Animation and pose files of the avatar: the humanoid retargeting and its writers (BVH, glTF,
pose CSV). Kept light: the command line reads the export options without NumPy."""
