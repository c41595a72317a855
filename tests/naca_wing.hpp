#pragma once
// The thick NACA 0012 test wing of the surface-panel tests (test_panels.cpp, test_panel_kernels.cpp):
// rectangular, semi-span 4 m and chord 1 m (aspect ratio 8 with its mirror image), cosine spacing.
#include "swirl/aero/airfoil.hpp"
#include "swirl/aero/wing.hpp"

inline swirl::aero::WingSpec naca_wing(int nc, int ns, bool symmetric = true) {
  using namespace swirl::aero;
  WingSpec w;
  w.semi_span = 4.0;  // AR 8 with its mirror image
  w.chord = 1.0;
  w.symmetric = symmetric;
  w.airfoil = Airfoil::parse("NACA0012");
  w.chordwise = nc;
  w.spanwise = ns;
  w.chord_spacing = Spacing::cosine;
  w.span_spacing = Spacing::cosine;
  return w;
}
