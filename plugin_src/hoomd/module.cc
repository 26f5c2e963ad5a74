// Python module of the hoomd.confsusp component.
#include "HeyesMelroseUpdater.h"
#include "LeesEdwards.h"
#include "OscillatoryWall.h"
#include "PairForces.h"

#include <pybind11/pybind11.h>

PYBIND11_MODULE(_confsusp, m)
    {
    hoomd::confsusp::detail::export_PairForces(m);
    hoomd::confsusp::detail::export_HeyesMelroseUpdater(m);
    hoomd::confsusp::detail::export_OscillatoryWall(m);
    hoomd::confsusp::detail::export_LeesEdwards(m);
    }
