#pragma once
// Text in pictures (captions, plot labels, marker names): DejaVu Sans (Debian's
// fonts-dejavu-core, or the TrueType file $ANIMKIT_FONT names) through stb_truetype, antialiased,
// with descenders and any character the font has; a tiny built-in 5×7 bitmap font when no font
// file can be read, so that a picture never fails for want of one.
#include <string_view>

#include "animkit/render/image.h"

namespace animkit::render {

inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;

/// Width in pixels of `text` (UTF-8) drawn at `scale` (the font 10 × scale pixels per em; the
/// bitmap font's pixels scale × scale blocks).
int text_width(std::string_view text, int scale = 1);
/// Height in pixels of one line at `scale` (ascent to descent).
int text_height(int scale = 1);
/// True when text is drawn with the TrueType font (false: the bitmap fallback).
bool truetype_font_loaded();

/// Draws `text` with its top-left corner at (x, y); clipped to the image.
void draw_text(Image& image, int x, int y, std::string_view text, Rgb color, int scale = 1, float opacity = 1.0f);

}  // namespace animkit::render
