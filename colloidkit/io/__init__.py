"""Files on disk: atomic run directories, hash-checked readers, trajectory export.
"""
