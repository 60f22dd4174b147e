//! A minimal markdown writer: headings, paragraphs, lists, tables and captioned figures.

/// Markdown text under construction.
#[derive(Debug, Clone, Default)]
pub struct Markdown {
    text: String,
    figures: usize,
}

impl Markdown {
    /// An empty document.
    pub fn new() -> Self {
        Self::default()
    }

    /// A heading of `level` (1..=6).
    pub fn heading(&mut self, level: usize, title: &str) -> &mut Self {
        self.text += &format!("{} {title}\n\n", "#".repeat(level.clamp(1, 6)));
        self
    }

    /// A paragraph (one blank line after it).
    pub fn para(&mut self, text: &str) -> &mut Self {
        self.text += text.trim_end();
        self.text += "\n\n";
        self
    }

    /// A bulleted list.
    pub fn bullets<S: AsRef<str>>(&mut self, items: &[S]) -> &mut Self {
        for i in items {
            self.text += &format!("- {}\n", i.as_ref());
        }
        self.text += "\n";
        self
    }

    /// A table; `|` in cells is escaped.
    pub fn table<S: AsRef<str>>(&mut self, header: &[&str], rows: &[Vec<S>]) -> &mut Self {
        let esc = |s: &str| s.replace('|', "\\|");
        self.text += &format!(
            "| {} |\n",
            header
                .iter()
                .map(|h| esc(h))
                .collect::<Vec<_>>()
                .join(" | ")
        );
        self.text += &format!("|{}\n", "---|".repeat(header.len()));
        for r in rows {
            self.text += &format!(
                "| {} |\n",
                r.iter()
                    .map(|c| esc(c.as_ref()))
                    .collect::<Vec<_>>()
                    .join(" | ")
            );
        }
        self.text += "\n";
        self
    }

    /// A figure: the PNG embedded, the caption below it numbered automatically, links to the
    /// SVG and the data files. Returns the figure number.
    pub fn figure(&mut self, stem: &str, caption: &str, data: &[&str]) -> usize {
        self.figures += 1;
        let n = self.figures;
        let links: Vec<String> = data.iter().map(|d| format!("[{d}]({d})")).collect();
        self.text += &format!(
            "![Figure {n}: {stem}]({stem}.png)\n\n**Figure {n}.** {}  \nVector version: [{stem}.svg]({stem}.svg); data: {}.\n\n",
            caption.trim_end(),
            links.join(", ")
        );
        n
    }

    /// A fenced code block.
    pub fn code(&mut self, lang: &str, body: &str) -> &mut Self {
        self.text += &format!("```{lang}\n{}\n```\n\n", body.trim_end());
        self
    }

    /// The text so far.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// The document's text.
    pub fn into_string(self) -> String {
        self.text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_and_figure_shape() {
        let mut m = Markdown::new();
        m.table(&["a", "b"], &[vec!["1", "x|y"]]);
        assert_eq!(m.as_str(), "| a | b |\n|---|---|\n| 1 | x\\|y |\n\n");
        let n = m.figure("fig1", "Caption.", &["d.csv"]);
        assert_eq!(n, 1);
        assert!(m.as_str().contains("![Figure 1: fig1](fig1.png)"));
        assert!(m.as_str().contains("**Figure 1.** Caption."));
        assert_eq!(m.figure("fig2", "C", &[]), 2);
    }
}
