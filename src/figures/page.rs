//! index.html: the run's title, description and summary, then each figure (the SVG files
//! beside the page, so the page stays small and each figure can be opened or copied alone).

use quick_xml::escape::escape;

use super::{CSV, Figure, Page};

const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;\
margin:0 auto;max-width:1000px;padding:1em;color:#222}\
pre{background:#f6f6f6;padding:.8em;overflow-x:auto;font-size:.9em}\
figure{margin:1.5em 0}img{max-width:100%;height:auto;border:1px solid #ddd}\
figcaption{color:#555;font-size:.9em}";

/// The page for `page`'s run showing `figures`.
pub(super) fn index_html(page: &Page, figures: &[Figure]) -> String {
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{title}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<h1>{title}</h1>\n",
        title = escape(page.title.as_str())
    );
    if !page.description.is_empty() {
        html += &format!("<p>{}</p>\n", escape(page.description.as_str()));
    }
    html += &format!(
        "<h2>Summary</h2>\n<pre>{}</pre>\n<p>The flight log: <a href=\"{CSV}\">{CSV}</a> \
         (paper frame: x forward at the start, y left, z up; SI units, angles in degrees).</p>\n",
        escape(page.summary.trim_end())
    );
    for f in figures {
        html += &format!(
            "<figure>\n<a href=\"{file}\"><img src=\"{file}\" alt=\"{title}\"></a>\n\
             <figcaption>{title} ({file})</figcaption>\n</figure>\n",
            file = f.file,
            title = escape(f.title),
        );
    }
    html + "</body>\n</html>\n"
}
