//! `index.html` of `ftloc locate --plot DIR`: one self-contained page (inline
//! CSS, no script, no network) with the run's summary, the contacts table
//! (the table output's numbers) and every picture by its relative path, so
//! that it opens from the folder and moves with it.

use std::fmt::Write as _;

use ftloc_io::contact_json::LocateJson;

use super::plot_contact::CONTACT_SIZE;
use super::plot_timeline::TIMELINE_SIZE;
use crate::locate::output::contact_rows;
use crate::text_table::Align;

/// The page's style sheet.
const STYLE: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:24px;color:#141414;background:#fff}\
h1{font-size:1.4em}h2{font-size:1.15em;margin-top:1.6em}\
table{border-collapse:collapse;font-size:.9em}th,td{border:1px solid #bbb;padding:3px 8px}\
th{background:#eef3f8}td.r{text-align:right;font-variant-numeric:tabular-nums}\
tr.flagged td{background:#fbe9dd}img{max-width:100%;height:auto;border:1px solid #ccc}\
figure{margin:1em 0}figcaption{font-size:.9em;color:#333}p.warn{color:#8a3b00}";

/// Escapes text for HTML.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// The page for `json`, whose pictures are `timeline` and `contacts`
/// (file names relative to the page, in the contacts' order).
pub fn page(json: &LocateJson, timeline: &str, contacts: &[String]) -> String {
    let mut s = String::new();
    let log = json.log.as_ref();
    let file = log.map_or("log", |l| l.file.as_str());
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>ftloc: {}</title>\n\
         <style>{STYLE}</style>\n</head>\n<body>\n<h1>ftloc locate: {}</h1>\n",
        escape(file),
        escape(file)
    );
    let n = json.contacts.len();
    let _ = writeln!(
        s,
        "<p>{} samples over {:.3} s{}, method {}: <b>{n} contact{}</b>, {} spike{} removed. \
         Points in the sensor frame <code>{}</code>; ± is one standard deviation per axis.</p>",
        log.map_or(0, |l| l.samples),
        log.and_then(|l| Some(l.t_last? - l.t_first?)).unwrap_or(0.0),
        log.and_then(|l| l.rate_hz)
            .map_or(String::new(), |r| format!(" at {r} Hz")),
        escape(&json.method),
        if n == 1 { "" } else { "s" },
        log.map_or(0, |l| l.spikes),
        if log.map_or(0, |l| l.spikes) == 1 { "" } else { "s" },
        escape(&json.frame),
    );
    for w in json.warnings.iter().flatten() {
        let _ = writeln!(s, "<p class=\"warn\">warning: {}</p>", escape(w));
    }
    let _ = writeln!(
        s,
        "<h2>Timeline</h2>\n<figure><a href=\"{t}\"><img src=\"{t}\" alt=\"force and torque over the whole log\" \
         width=\"{tw}\" height=\"{th}\"></a>\n<figcaption>Force and torque over the whole log (min/max per pixel column), \
         events shaded and numbered (vermillion: flagged), spikes marked, baselines drawn.</figcaption></figure>",
        t = escape(timeline),
        tw = TIMELINE_SIZE.0,
        th = TIMELINE_SIZE.1
    );
    if n > 0 {
        let (columns, rows) = contact_rows(json);
        s.push_str("<h2>Contacts</h2>\n<table>\n<tr>");
        for (name, _) in &columns {
            let _ = write!(s, "<th>{}</th>", escape(name));
        }
        s.push_str("</tr>\n");
        for (i, row) in rows.iter().enumerate() {
            let flagged = !json.contacts[i].flags.is_empty();
            let _ = write!(s, "<tr{}>", if flagged { " class=\"flagged\"" } else { "" });
            for (k, (cell, (_, align))) in row.iter().zip(&columns).enumerate() {
                let class = if *align == Align::Right { " class=\"r\"" } else { "" };
                if k == 0 {
                    let _ = write!(s, "<td{class}><a href=\"#contact-{}\">{}</a></td>", i + 1, escape(cell));
                } else {
                    let _ = write!(s, "<td{class}>{}</td>", escape(cell));
                }
            }
            s.push_str("</tr>\n");
        }
        s.push_str("</table>\n");
    }
    for (i, name) in contacts.iter().enumerate() {
        let _ = writeln!(
            s,
            "<h2 id=\"contact-{k}\">Contact {k}</h2>\n<figure><a href=\"{f}\"><img src=\"{f}\" alt=\"contact {k}\" \
             width=\"{cw}\" height=\"{ch}\" loading=\"lazy\"></a></figure>",
            k = i + 1,
            f = escape(name),
            cw = CONTACT_SIZE.0,
            ch = CONTACT_SIZE.1
        );
    }
    let _ = writeln!(
        s,
        "<p>Written by ftloc {}. The pictures: docs/locate.md, section \"Pictures\".</p>\n</body>\n</html>",
        escape(json.ftloc_version.as_deref().unwrap_or(env!("CARGO_PKG_VERSION")))
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped() {
        assert_eq!(escape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
    }

    #[test]
    fn the_page_links_every_picture() {
        let json = LocateJson::new("lsq", Vec::new());
        let names = vec!["contact-01.png".to_owned(), "contact-02.png".to_owned()];
        let html = page(&json, "timeline.png", &names);
        for n in ["timeline.png", "contact-01.png", "contact-02.png"] {
            assert!(html.contains(&format!("src=\"{n}\"")), "{html}");
        }
        assert!(!html.contains("<script"));
    }
}
