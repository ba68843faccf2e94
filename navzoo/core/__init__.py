"""Small shared maths: angles, rotations and quaternions, ray casting, geometry, validated configs, seed ranges."""
