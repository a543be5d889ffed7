#include "sphswe/io/hdf5_handle.hpp"

namespace sphswe::io {

std::string hdf5_error_detail() {
  std::string detail;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* error, void* data) -> herr_t {
        auto& text = *static_cast<std::string*>(data);
        if (n < 2 && error->desc && *error->desc) {
          if (!text.empty()) text += "; ";
          text += error->desc;
        }
        return 0;
      },
      &detail);
  H5Eclear2(H5E_DEFAULT);
  return detail;
}

}  // namespace sphswe::io
