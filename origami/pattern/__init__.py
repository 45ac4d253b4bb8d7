"""Crease patterns: the FOLD data model, file I/O, faces, triangulation and a library.

>>> from origami.pattern import library, triangulate, topology_summary
>>> cp = library.miura_ori(m=2, n=2)
>>> topology_summary(cp)["interior_vertices"], triangulate(cp).is_triangulated
(1, True)
"""

from origami.lazy import lazy_attributes

#: Public name -> the module that defines it (imported on first use, PEP 562: a scene that
#: needs the library and the mesher does not import the SVG reader, the planariser or
#: shapely's users).
_LAZY = {
    "face_at_point": "origami.pattern.faces",
    "planar_faces": "origami.pattern.faces",
    "with_faces": "origami.pattern.faces",
    "fold_to_pattern": "origami.pattern.fold_io",
    "pattern_to_fold": "origami.pattern.fold_io",
    "read_fold": "origami.pattern.fold_io",
    "write_fold": "origami.pattern.fold_io",
    "fold_angles": "origami.pattern.geometry",
    "load": "origami.pattern.io",
    "save": "origami.pattern.io",
    "triangle_quality": "origami.pattern.mesh",
    "triangulate": "origami.pattern.mesh",
    "ASSIGNMENTS": "origami.pattern.model",
    "CreasePattern": "origami.pattern.model",
    "validate_arrays": "origami.pattern.model",
    "PatternWarning": "origami.pattern.planarize",
    "planarize": "origami.pattern.planarize",
    "pattern_to_svg": "origami.pattern.svg_io",
    "read_svg": "origami.pattern.svg_io",
    "svg_to_pattern": "origami.pattern.svg_io",
    "write_svg": "origami.pattern.svg_io",
    "boundary_vertex_mask": "origami.pattern.topology",
    "topology_summary": "origami.pattern.topology",
}


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY,
                                       modules={"library": "origami.pattern.library"})


__all__ = [
    "ASSIGNMENTS",
    "CreasePattern",
    "PatternWarning",
    "boundary_vertex_mask",
    "face_at_point",
    "fold_angles",
    "fold_to_pattern",
    "library",
    "load",
    "pattern_to_fold",
    "pattern_to_svg",
    "planar_faces",
    "planarize",
    "read_fold",
    "read_svg",
    "save",
    "svg_to_pattern",
    "topology_summary",
    "triangle_quality",
    "triangulate",
    "validate_arrays",
    "with_faces",
    "write_fold",
    "write_svg",
]
