"""gmsh models of the scenes' meridional sections → dolfinx meshes with enumerated markers."""
