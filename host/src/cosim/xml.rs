//! The little XML the SSP files need: a document read into a tree of elements (names without
//! their namespace prefix, attributes, children), and escaping for the writers.
//!
//! SSP 1.0 files use three namespaces (`ssd`, `ssc`, `ssv`) whose prefixes are the writer's
//! choice; the reader matches elements by their local name, so any prefix is accepted.

use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};

/// One element: its local name, its attributes (local names too) and its child elements.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Element {
    pub name: String,
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
}

impl Element {
    /// The value of an attribute.
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(key, _)| key == name)
            .map(|(_, value)| value.as_str())
    }

    /// The first child element of this name.
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    /// Every child element of this name, in document order.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// A required attribute, or an error naming the element.
    pub fn required(&self, name: &str) -> Result<&str, String> {
        self.attribute(name)
            .ok_or_else(|| format!("<{}> has no attribute {name}", self.name))
    }
}

fn local(name: &str) -> String {
    name.rsplit_once(':')
        .map_or(name, |(_, local)| local)
        .to_string()
}

fn element(start: &BytesStart) -> Result<Element, String> {
    let mut attributes = Vec::new();
    for attribute in start.attributes() {
        let attribute = attribute.map_err(|e| format!("bad attribute: {e}"))?;
        let key = attribute.key.as_ref();
        // Namespace declarations are not attributes of the model.
        if key == "xmlns" || key.starts_with("xmlns:") {
            continue;
        }
        let value = attribute
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|e| format!("bad attribute value: {e}"))?;
        attributes.push((local(key), value.into_owned()));
    }
    Ok(Element {
        name: local(start.name().as_ref()),
        attributes,
        children: Vec::new(),
    })
}

/// Reads a document and returns its root element.
pub fn parse(text: &str) -> Result<Element, String> {
    let mut reader = quick_xml::Reader::from_str(text);
    let line = |position: u64| {
        let end = (position as usize).min(text.len());
        text[..end].bytes().filter(|&b| b == b'\n').count() + 1
    };
    // The open elements; the root stays at the bottom.
    let mut open: Vec<Element> = Vec::new();
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("line {}: XML syntax: {e}", line(reader.buffer_position())))?;
        match event {
            Event::Start(start) => open.push(
                element(&start)
                    .map_err(|e| format!("line {}: {e}", line(reader.buffer_position())))?,
            ),
            Event::Empty(start) => {
                let done = element(&start)
                    .map_err(|e| format!("line {}: {e}", line(reader.buffer_position())))?;
                match open.last_mut() {
                    Some(parent) => parent.children.push(done),
                    None => return Ok(done),
                }
            }
            Event::End(_) => {
                let done = open.pop().ok_or("an end tag without a start tag")?;
                match open.last_mut() {
                    Some(parent) => parent.children.push(done),
                    None => return Ok(done),
                }
            }
            Event::Eof => return Err("the document has no complete root element".to_string()),
            _ => {}
        }
    }
}

/// Text for an attribute value between double quotes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' => out.push_str("&#10;"),
            '\t' => out.push_str("&#9;"),
            '\r' => out.push_str("&#13;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{escape, parse};

    #[test]
    fn elements_are_read_by_local_name_with_their_attributes() {
        let root = parse(
            "<?xml version=\"1.0\"?>\n<a:Root xmlns:a=\"urn:x\" k=\"1\"><a:Child n=\"x &amp; y\"/>\
             <Other><a:Child n=\"2\"></a:Child></Other></a:Root>",
        )
        .unwrap();
        assert_eq!(root.name, "Root");
        assert_eq!(root.attributes, [("k".to_string(), "1".to_string())]);
        assert_eq!(root.child("Child").unwrap().attribute("n"), Some("x & y"));
        let other = root.child("Other").unwrap();
        assert_eq!(other.children_named("Child").count(), 1);
        assert_eq!(other.children[0].attribute("n"), Some("2"));
        assert!(root.required("missing").unwrap_err().contains("<Root>"));
    }

    #[test]
    fn broken_documents_are_errors() {
        assert!(parse("").is_err());
        assert!(parse("<a><b></a>").is_err());
        assert!(parse("<a>").is_err());
    }

    #[test]
    fn escaped_text_reads_back_unchanged() {
        let text = "a<b>&\"c\"\nd\te";
        let root = parse(&format!("<r v=\"{}\"/>", escape(text))).unwrap();
        assert_eq!(root.attribute("v"), Some(text));
    }
}
