//! The gallery's `index.html`: every figure with its slide, what to look at, its parameters
//! and the scene files it comes from.

use super::{Figure, Made};
use std::fmt::Write;

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1320px;margin:2em auto;padding:0 1em;\
color:#222;line-height:1.45}h1{margin-bottom:.2em}section{margin:2.2em 0;padding-top:1em;\
border-top:1px solid #ddd}h2{margin:.2em 0 .5em}.slide{color:#777;font-weight:normal}\
img{max-width:100%;height:auto;image-rendering:auto;border:1px solid #ccc}\
.look{font-size:1.08em;background:#f4f6fa;padding:.5em .8em;border-left:4px solid #5a7bd5}\
ul.params{font-family:monospace;font-size:.92em;color:#333}code{background:#f2f2f2;\
padding:0 .25em}";

/// The page for the figures in `made`, in order.
pub fn index(made: &[(&Figure, Made)]) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>litpipe: figures for Illumination and Shading</title>\n<style>{STYLE}</style>\n\
         </head>\n<body>\n<h1>Illumination and Shading: the figures</h1>\n\
         <p>Rendered by <code>litpipe gallery</code>, the lecture's pipeline on the CPU. Each \
         figure comes from a scene file in <a href=\"scenes/\">scenes/</a>: copy one, edit it \
         and render it with <code>litpipe render FILE</code>, or run \
         <code>litpipe gallery --scenes DIR -o OUT</code> on a folder of edited copies. \
         Panels are listed left to right, top to bottom. Heat maps run from black (0) \
         through purple and orange to pale yellow (the maximum given): \
         <img src=\"heat-scale.png\" alt=\"heat scale\" style=\"vertical-align:middle;\
         width:160px;height:10px\"></p>\n<nav><ul>\n"
    );
    for (f, _) in made {
        let _ = writeln!(
            s,
            "<li><a href=\"#{id}\">Slide {slide}: {title}</a></li>",
            id = f.id,
            slide = escape(f.slide),
            title = escape(f.title)
        );
    }
    s.push_str("</ul></nav>\n");
    for (f, m) in made {
        let _ = write!(
            s,
            "<section id=\"{id}\">\n<h2><span class=\"slide\">Slide {slide}</span> {title}</h2>\n\
             <img src=\"{id}.png\" width=\"{w}\" height=\"{h}\" alt=\"{title}\">\n\
             <p class=\"look\">{look}</p>\n<ul class=\"params\">\n",
            id = f.id,
            slide = escape(f.slide),
            title = escape(f.title),
            look = escape(f.look),
            w = m.image.width,
            h = m.image.height,
        );
        for p in &m.params {
            let _ = writeln!(s, "<li>{}</li>", escape(p));
        }
        s.push_str("</ul>\n");
        if !f.scenes.is_empty() {
            s.push_str("<p>Scene files: ");
            let links: Vec<String> = f
                .scenes
                .iter()
                .map(|n| format!("<a href=\"scenes/{n}\">{n}</a>", n = escape(n)))
                .collect();
            s.push_str(&links.join(", "));
            s.push_str("</p>\n");
        }
        s.push_str("</section>\n");
    }
    s.push_str("</body>\n</html>\n");
    s
}
