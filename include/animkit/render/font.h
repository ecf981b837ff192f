#pragma once
// A tiny built-in bitmap font for captions and plot labels, so pictures need no font files.
#include <string_view>

#include "animkit/render/image.h"

namespace animkit::render {

inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;

/// Width in pixels of `text` drawn at `scale` (each font pixel a scale × scale block).
int text_width(std::string_view text, int scale = 1);
/// Height in pixels of one line at `scale`.
inline int text_height(int scale = 1) { return kGlyphHeight * scale; }

/// Draws `text` with its top-left corner at (x, y); clipped to the image.
void draw_text(Image& image, int x, int y, std::string_view text, Rgb color, int scale = 1, float opacity = 1.0f);

}  // namespace animkit::render
