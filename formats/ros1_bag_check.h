// A walk over the records of a ROS 1 bag (format 2.0) before librosbag_storage opens it.
// rosbag trusts every length it reads: a header_len, data_len or chunk size of 2 GB in a 16 kB
// file makes it allocate 2 GB (found by tests/fuzz ros1_bag). This checks, without allocating
// more than one record header, that every top-level record and every record inside an
// uncompressed chunk fits in the file, that the bag header, chunk infos and index entries
// point at records that exist, and that a chunk's declared size is plausible.
#pragma once

#include <cstdint>
#include <string>

namespace hm::formats {

// Throws FormatError(path, 0, "... at byte N: ...") for the first record that does not fit.
void CheckRos1BagRecords(const std::string& path, uint64_t file_bytes);

}  // namespace hm::formats
