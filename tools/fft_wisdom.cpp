// build/ff_wisdom > kernels/fftw_wisdom.inc: FFTW_MEASURE plans of the Poisson plane transforms
// (kernels/fourier_toeplitz.hpp) and of the vector potential's z-columns
// (kernels/vector_potential.hpp) for the usual grids, in double and float, exported as wisdom. Run
// it on the machine kind the code runs on; where the wisdom does not import, plans are
// FFTW_ESTIMATE. The plans already shipped are kept (their runs keep their bits); --fresh plans
// everything anew.
#include <cstdio>
#include <string>

#include "kernels/fourier_toeplitz.hpp"

namespace {

template <class T>
std::string wisdom_of(const int* grids, int count, bool fresh) {
  using api = ff::fftw_api<T>;
  api::forget_wisdom();  // then the shipped plans, kept as they are (--fresh: planned anew)
  if (!fresh) api::import_wisdom(sizeof(T) == 8 ? ff::wisdom_double : ff::wisdom_float);
  for (int i = 0; i < count; ++i) {
    const ff::grid_shape g = ff::make_shape<T>(grids[i]);
    ff::spectrum<T> sp(g.n);
    ff::aligned_vector<T> plane(g.sz);
    for (bool fwd : {true, false}) {
      auto p = api::plan_plane(g.n, int(g.sy), plane.data(), sp.plane(0), fwd, FFTW_MEASURE);
      api::destroy(p);
      p = api::plan_columns(g.n, g.n / 2 + 1, g.n / 2 + 1, sp.plane(0),
                            fwd ? FFTW_FORWARD : FFTW_BACKWARD, FFTW_MEASURE);
      api::destroy(p);
    }
    std::fprintf(stderr, "ff_wisdom: %s %d^2 planned\n", sizeof(T) == 8 ? "double" : "float", g.n);
  }
  return api::export_wisdom();
}

}  // namespace

int main(int argc, char** argv) {
  const bool fresh = argc > 1 && std::string(argv[1]) == "--fresh";
  const int grids[] = {16, 24, 32, 40, 48, 64, 80, 96, 128, 160, 192, 256};
  const int count = sizeof grids / sizeof grids[0];
  const std::string d = wisdom_of<double>(grids, count, fresh),
                    f = wisdom_of<float>(grids, count, fresh);
  std::printf(
      "// FFTW wisdom for the Poisson plane transforms and the vector potential's z-columns "
      "(grids\n"
      "// 16 to 256, double and float),\n"
      "// made by build/ff_wisdom (tools/fft_wisdom.cpp); regenerate it there, do not edit.\n"
      "namespace ff {\ninline const char* wisdom_double = R\"FFW(%s)FFW\";\n"
      "inline const char* wisdom_float = R\"FFW(%s)FFW\";\n}  // namespace ff\n",
      d.c_str(), f.c_str());
}
