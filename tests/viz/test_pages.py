"""The page kit (edqd.viz.pages): the HTML documents and the SVG that carries a GIF."""

from __future__ import annotations

import base64
import xml.etree.ElementTree as ET

import pytest
from PIL import Image

from edqd.viz.pages import CSS, config_page, gif_svg, page


def test_a_page_has_its_title_escaped_once_as_title_and_heading_and_the_body_as_given():
    html = page("A < B & C", "<p>body</p>")
    assert html.startswith("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>A &lt; B &amp; C</title>")
    assert CSS in html
    assert "<h3>A &lt; B &amp; C</h3>\n<p>body</p>\n</body></html>\n" in html


def test_the_config_page_escapes_the_yaml_and_names_the_preset():
    html = config_page("a: <1>\n", "smoke")
    assert "<b>smoke</b>" in html
    assert "<pre style=\"font-size: 12px\">a: &lt;1&gt;\n</pre>" in html
    assert html.endswith("</body></html>\n")


def test_gif_svg_holds_the_gif_at_its_size(tmp_path):
    gif = tmp_path / "a.gif"
    frames = [Image.new("P", (7, 5), k) for k in range(3)]
    frames[0].save(gif, save_all=True, append_images=frames[1:], duration=50)
    root = ET.fromstring(gif_svg(gif))
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    (image,) = root.findall("{http://www.w3.org/2000/svg}image")
    assert (root.get("width"), root.get("height"), image.get("width"), image.get("height")) == ("7", "5") * 2
    prefix = "data:image/gif;base64,"
    assert image.get("href").startswith(prefix)
    assert base64.b64decode(image.get("href")[len(prefix):]) == gif.read_bytes()


def test_gif_svg_refuses_what_is_not_a_gif(tmp_path):
    png = tmp_path / "a.png"
    Image.new("RGB", (3, 2)).save(png)
    with pytest.raises(ValueError, match=r"needs a \.gif"):
        gif_svg(png)
    fake = tmp_path / "b.gif"
    fake.write_bytes(png.read_bytes())
    with pytest.raises(ValueError, match=r"needs a \.gif"):
        gif_svg(fake)
