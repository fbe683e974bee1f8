// Shape computation cost: a live view redraws a 200-point centre line at 60 Hz.
#include <benchmark/benchmark.h>

#include "tentacle/geometry/shape.h"

namespace {

void BM_Shape200(benchmark::State& state) {
  tentacle::geometry::ShapeModel model(
      tentacle::geometry::ComputeDesign(tentacle::geometry::DesignParams{}));
  tentacle::geometry::ShapePoints points(200, 2);
  double rotation = 0.0;
  for (auto _ : state) {
    model.ComputeShape(rotation, points);
    benchmark::DoNotOptimize(points.data());
    rotation = rotation >= 600.0 ? 0.0 : rotation + 7.0;
  }
}
BENCHMARK(BM_Shape200)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
