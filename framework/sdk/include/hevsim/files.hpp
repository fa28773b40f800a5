#pragma once
/// Reading files a scenario names: only regular files, never more than a stated size, never
/// blocking (a FIFO or a device is refused before it is read).
#include <cstddef>
#include <hevsim/export.hpp>
#include <string>

HEVSIM_SDK_API_BEGIN
namespace hevsim {

/// Reads the whole of `path` into `out` when it is a regular file (symbolic links followed) of at
/// most `max_bytes`. Otherwise returns false with `error` saying why, e.g. "cannot open file
/// '/x' (No such file or directory)", "'/x' is a FIFO, not a regular file", "'/x' is 2.1 GiB,
/// more than the limit of 64 MiB for data files" (`what` names the kind: "data files"). With
/// `name_path` false the messages leave the path out ("cannot open file (Permission denied)"),
/// for errors already located at the file.
bool read_regular_file(const std::string& path, std::size_t max_bytes, const std::string& what, std::string& out,
                       std::string& error, bool name_path = true);

/// The same checks without reading: "" when `path` is a readable regular file of at most
/// `max_bytes`, else the reason.
std::string check_regular_file(const std::string& path, std::size_t max_bytes, const std::string& what,
                               bool name_path = true);

/// "1 MiB", "64 MiB", "2.1 GiB", "512 B": a byte count for messages.
std::string format_bytes(double bytes);

}  // namespace hevsim
HEVSIM_SDK_API_END
