"""Fails unless a viewer screenshot has content: at least 1000 px wide, 200 colours and some
contrast (a blank or single-colour window fails). Used by viewer-check.sh and
viewer-newer-check.sh:  python3 scripts/png_not_blank.py FILE.png"""

import sys

from PIL import Image, ImageStat

img = Image.open(sys.argv[1]).convert("RGB")
colours = len(img.getcolors(maxcolors=1 << 20) or [])
spread = sum(ImageStat.Stat(img).stddev) / 3
if img.width < 1000 or colours < 200 or spread < 10:
    sys.exit(f"{sys.argv[1]} looks blank: {img.size}, {colours} colours, spread {spread:.1f}")
print(f"{sys.argv[1]}: {img.size[0]}x{img.size[1]}, {colours} colours, spread {spread:.1f}")
