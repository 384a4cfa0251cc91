#include "common.hpp"
#include "fmcwtrack/io/dca1000.hpp"

namespace fmcwtrack::bindings {

void register_io(py::module_& m) {
  using Cube = py::array_t<std::complex<float>, py::array::c_style>;
  using Raw = py::array_t<std::int16_t, py::array::c_style | py::array::forcecast>;
  m.def(
      "decode_dca1000_frame",
      [](Raw raw, int chirps, int rx, int samples, bool iq_swap) {
        const CubeShape shape{chirps, rx, samples};
        Cube cube({chirps, rx, samples});
        const Status s =
            decode_dca1000_frame(raw.data(), static_cast<std::size_t>(raw.size()), shape, iq_swap,
                                 cube.mutable_data(), static_cast<std::size_t>(cube.size()));
        check(s, "decode_dca1000_frame");
        return cube;
      },
      py::arg("raw"), py::arg("chirps"), py::arg("rx"), py::arg("samples"), py::arg("iq_swap"),
      "Decodes one frame of int16 LVDS data into a complex64 cube (chirp, rx, sample).");
  m.def(
      "encode_dca1000_frame",
      [](Cube cube, bool iq_swap) {
        if (cube.ndim() != 3)
          raise_status(Status::invalid("cube", "must be 3-D (chirp, rx, sample)"));
        const CubeShape shape{static_cast<int>(cube.shape(0)), static_cast<int>(cube.shape(1)),
                              static_cast<int>(cube.shape(2))};
        py::array_t<std::int16_t> raw(static_cast<py::ssize_t>(shape.size() * 2));
        const Status s =
            encode_dca1000_frame(cube.data(), static_cast<std::size_t>(cube.size()), shape, iq_swap,
                                 raw.mutable_data(), static_cast<std::size_t>(raw.size()));
        check(s, "encode_dca1000_frame");
        return raw;
      },
      py::arg("cube"), py::arg("iq_swap"),
      "Encodes a complex64 cube (chirp, rx, sample) as int16 LVDS data (rounded, saturated).");
}

}  // namespace fmcwtrack::bindings
