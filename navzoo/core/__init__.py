"""Small shared maths: angles, ray casting, geometry, validated configs."""
