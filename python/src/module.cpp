// bumpkit Python bindings: the compiled module bumpkit._bumpkit. The
// package bumpkit (python/bumpkit/__init__.py) re-exports it with the Error
// hierarchy of bumpkit/_errors.py.
#include "bumpkit/version.hpp"
#include "common.hpp"

PYBIND11_MODULE(_bumpkit, m) {
    namespace bp = bumpkit::py_bindings;
    m.attr("__version__") = BUMPKIT_VERSION_STRING;
    m.doc() =
        "bumpkit: normal maps from numpy (height -> normal maps, polar maps, shading "
        "previews, MIP chains, block compression).";
    bp::bind_io(m);
    bp::bind_height(m);
    bp::bind_normals(m);
    bp::bind_shade(m);
    bp::bind_checks(m);
    bp::bind_bcn(m);
}
