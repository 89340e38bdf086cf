# Scene compiler (namespace scene): glTF loading, normalisation, kd-tree and GrUG builders,
# memory image, native reference tracers and the Embree reference.
