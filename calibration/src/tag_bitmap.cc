#include "whirl/calibration/tag_bitmap.h"

#include <stdexcept>
#include <string>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
}

namespace whirl::calibration {

TagBitmap MakeTagBitmap(TagFamily family, int id) {
  apriltag_family_t* f = family == TagFamily::kTag36h11 ? tag36h11_create()
                                                         : tagStandard41h12_create();
  if (id < 0 || id >= static_cast<int>(f->ncodes)) {
    family == TagFamily::kTag36h11 ? tag36h11_destroy(f) : tagStandard41h12_destroy(f);
    throw std::invalid_argument("tag id " + std::to_string(id) + " not in family " +
                                TagFamilyName(family));
  }
  image_u8_t* im = apriltag_to_image(f, id);
  TagBitmap bm;
  bm.total_cells = f->total_width;
  bm.border_cells = f->width_at_border;
  bm.px.resize(static_cast<size_t>(im->width) * im->height);
  for (int r = 0; r < im->height; ++r) {
    for (int c = 0; c < im->width; ++c) bm.px[r * im->width + c] = im->buf[r * im->stride + c];
  }
  image_u8_destroy(im);
  family == TagFamily::kTag36h11 ? tag36h11_destroy(f) : tagStandard41h12_destroy(f);
  return bm;
}

}  // namespace whirl::calibration
