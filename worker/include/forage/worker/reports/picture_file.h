// Writing a picture drawn as SVG in the format its file name asks for.
#ifndef FORAGE_WORKER_REPORTS_PICTURE_FILE_H_
#define FORAGE_WORKER_REPORTS_PICTURE_FILE_H_

#include <string>

namespace forage::worker {

// Whether WritePicture() takes `path`'s extension: .svg, .png or .pdf (any case).
[[nodiscard]] bool IsPictureFormat(const std::string& path);

// Whether what writing `path` needs is there (rsvg-convert on PATH for .png
// and .pdf), so that a missing converter is said before any trial runs; false
// with *error naming the path and the package.
[[nodiscard]] bool PictureConverterFound(const std::string& path, std::string* error);

// Writes `svg` to `path`: .svg as it is; .png (at twice the SVG's pixel size)
// or .pdf converted by rsvg-convert (librsvg, Debian's librsvg2-bin). False
// with *error when the extension is another, rsvg-convert is missing or fails,
// or the file cannot be written. Never leaves a partial file behind.
[[nodiscard]] bool WritePicture(const std::string& svg, const std::string& path,
                                std::string* error);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_REPORTS_PICTURE_FILE_H_
