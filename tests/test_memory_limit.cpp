#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"

using namespace loosepack;

TEST_CASE("memory estimate of a relaxation is linear in N and in the contacts", "[memory]") {
  for (int dim : {2, 3}) {
    for (bool frictional : {false, true}) {
      CAPTURE(dim, frictional);
      const auto f = [&](double n, double c) { return protocol_bytes(dim, n, c, frictional); };
      CHECK(f(0, 0) == 0.0);
      const double per_particle = f(1000, 0) / 1000;
      const double per_contact = f(0, 1000) / 1000;
      CHECK(per_particle > 0.0);
      CHECK(per_contact > 0.0);
      for (double n : {2.0, 1024.0, 1e6, 2e9}) {
        CHECK(f(n, 0) == Approx(per_particle * n).epsilon(1e-12));
        CHECK(f(n, 3 * n) == Approx(f(n, 0) + f(0, 3 * n)).epsilon(1e-12));
      }
      // A decompression assumes the most contacts a packing can have.
      const double d1 = decompression_bytes(dim, 1e4, frictional) - baseline_bytes;
      const double d2 = decompression_bytes(dim, 2e4, frictional) - baseline_bytes;
      CHECK(d2 == Approx(2 * d1).epsilon(1e-12));
      CHECK(d1 == Approx(f(1e4, 1e4 * max_contacts_per_particle(dim))).epsilon(1e-12));
    }
  }
  // Friction adds rotations and springs.
  CHECK(protocol_bytes(3, 1000, 3000, true) > protocol_bytes(3, 1000, 3000, false));
}

TEST_CASE("memory estimates lie above the measured peaks", "[memory]") {
  // Peak RSS (GNU time, OPENBLAS_NUM_THREADS=1) above the executable's 10 MB baseline.
  // Rigidity: loosepack analyse on jammed 3D states (N = 1024; 8192, a tiled jammed state;
  // 16384, benchmarks/bench_analyse.sh, 0.8 GB) and tiled jammed 2D states (16384, 65536).
  CHECK(rigidity_bytes(3, 1024, false) >= 22e6);
  CHECK(rigidity_bytes(3, 8192, false) >= 275e6);
  CHECK(rigidity_bytes(3, 16384, false) >= 0.8e9);
  CHECK(rigidity_bytes(3, 1024, true) >= 24e6);   // data/scenes/f3d_mu0.1.json
  CHECK(rigidity_bytes(3, 8192, true) >= 0.88e9);  // the same tiled 2 x 2 x 2
  CHECK(rigidity_bytes(2, 16384, false) >= 60e6);
  CHECK(rigidity_bytes(2, 65536, false) >= 251e6);
  // loosepack minimise of a 3D N = 16384 state listing 54,817 contacts: 130 MB.
  CHECK(protocol_bytes(3, 16384, 54817, false) >= 130e6);
  // The sparse factors fill in: the analysis costs more per particle as N grows.
  for (int dim : {2, 3})
    CHECK(rigidity_bytes(dim, 1e6, false) / 1e6 > rigidity_bytes(dim, 1e4, false) / 1e4);
}

TEST_CASE("a request beyond the free memory is refused naming both figures", "[memory]") {
  const auto free = available_memory_bytes();
  REQUIRE(free.has_value());
  CHECK(*free > 1e6);
  CHECK_NOTHROW(require_memory(1e3, "a tiny run", "test"));
  try {
    require_memory(*free * 4, "decompress --n 2000000000", "test");
    FAIL("not refused");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("decompress --n 2000000000") != std::string::npos);
    CHECK(what.find(format_bytes(*free * 4)) != std::string::npos);
    CHECK(what.find("available") != std::string::npos);
  }
  CHECK(format_bytes(2.5e9) == "2.5 GB");
  CHECK(format_bytes(3.4e8) == "340 MB");
}
