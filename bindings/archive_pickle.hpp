// Pickling of the models through their archives (io/model_archive.hpp): the state is the archive
// text, so pickle, copy.deepcopy and multiprocessing (flexdyn.sweep's process pool, Dask) carry a
// model to another process exactly.
#pragma once
#include <string>

#include "convert.hpp"
#include "flexdyn/io/model_archive.hpp"

namespace flexdyn_py {

template <typename T, T (*from_archive)(const std::string&)>
auto archive_pickle() {
  return py::pickle([](const T& model) { return py::make_tuple(py::bytes(flexdyn::to_archive(model))); },
                    [](const py::tuple& state) {
                      if (state.size() != 1 || !py::isinstance<py::bytes>(state[0]))
                        throw flexdyn::ArgumentError("unpickling: the state is not a flexdyn model archive");
                      return from_archive(state[0].cast<std::string>());
                    });
}

}  // namespace flexdyn_py
