//! The XML itself: a small tokenizer (elements and attributes, comments, `<?…?>` and `<!…>`
//! skipped, the five predefined entities decoded) and Mitsuba's property accessors.

use irradiance_cache::glam::Vec3;

/// One XML element: its name, attributes and child elements (text is ignored).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Element {
    pub name: String,
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
}

impl Element {
    /// The value of attribute `name`.
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The child elements called `name`.
    pub(super) fn children_named<'a>(
        &'a self,
        name: &'a str,
    ) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The first child with attribute `name` = `value`, e.g. `<float name="fov" …>`.
    pub(super) fn property(&self, name: &str) -> Option<&Element> {
        self.children
            .iter()
            .find(|c| c.attribute("name") == Some(name))
    }

    pub(super) fn float(&self, name: &str) -> Option<f32> {
        self.property(name)?.attribute("value")?.trim().parse().ok()
    }

    pub(super) fn string(&self, name: &str) -> Option<&str> {
        self.property(name)?.attribute("value")
    }

    /// A plain colour property: `rgb`, `srgb`, `spectrum` (an RGB triple or one value) or
    /// `float`.
    pub(super) fn plain_colour(&self, name: &str) -> Option<Vec3> {
        let p = self.property(name)?;
        match p.name.as_str() {
            "rgb" | "srgb" | "spectrum" | "float" => parse_colour(p.attribute("value")?),
            _ => None,
        }
    }

    pub(super) fn boolean(&self, name: &str) -> bool {
        self.string(name).is_some_and(|v| v.trim() == "true")
    }
}

/// Parses an XML document into its root element.
///
/// # Errors
/// A message for unbalanced or malformed tags.
pub fn parse_xml(text: &str) -> Result<Element, String> {
    let mut stack: Vec<Element> = vec![Element::default()];
    let mut rest = text;
    while let Some(start) = rest.find('<') {
        rest = &rest[start..];
        let skip_to = |rest: &str, end: &str| {
            rest.find(end)
                .map(|i| i + end.len())
                .ok_or(format!("unterminated '{}'", &rest[..rest.len().min(20)]))
        };
        if rest.starts_with("<!--") {
            rest = &rest[skip_to(rest, "-->")?..];
        } else if rest.starts_with("<?") {
            rest = &rest[skip_to(rest, "?>")?..];
        } else if rest.starts_with("<!") {
            rest = &rest[skip_to(rest, ">")?..];
        } else if let Some(close) = rest.strip_prefix("</") {
            let end = close.find('>').ok_or("unterminated closing tag")?;
            let name = close[..end].trim();
            let element = stack.pop().filter(|_| !stack.is_empty());
            match element {
                Some(e) if e.name == name => stack
                    .last_mut()
                    .expect("the document element stays")
                    .children
                    .push(e),
                _ => return Err(format!("unexpected closing tag </{name}>")),
            }
            rest = &close[end + 1..];
        } else {
            let (element, self_closing, after) = open_tag(&rest[1..])?;
            if self_closing {
                stack
                    .last_mut()
                    .expect("the document element stays")
                    .children
                    .push(element);
            } else {
                stack.push(element);
            }
            rest = after;
        }
    }
    let mut document = stack.pop().filter(|_| stack.is_empty()).ok_or_else(|| {
        format!(
            "unclosed element <{}>",
            stack.last().map_or("", |e| e.name.as_str())
        )
    })?;
    match document.children.len() {
        1 => Ok(document.children.remove(0)),
        n => Err(format!("expected one document element, found {n}")),
    }
}

/// Reads `name a="v" …>` or `… />`: the element, whether it closes itself, the rest.
fn open_tag(s: &str) -> Result<(Element, bool, &str), String> {
    let name_end = s
        .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
        .ok_or("unterminated tag")?;
    let mut element = Element {
        name: s[..name_end].to_owned(),
        ..Element::default()
    };
    if element.name.is_empty() {
        return Err("empty tag name".into());
    }
    let mut rest = &s[name_end..];
    loop {
        rest = rest.trim_start();
        if let Some(after) = rest.strip_prefix("/>") {
            return Ok((element, true, after));
        }
        if let Some(after) = rest.strip_prefix('>') {
            return Ok((element, false, after));
        }
        let eq = rest
            .find('=')
            .ok_or(format!("attribute without value in <{}>", element.name))?;
        let key = rest[..eq].trim().to_owned();
        let value = rest[eq + 1..].trim_start();
        let quote = value
            .chars()
            .next()
            .filter(|c| *c == '"' || *c == '\'')
            .ok_or(format!("unquoted attribute '{key}'"))?;
        let end = value[1..]
            .find(quote)
            .ok_or(format!("unterminated attribute '{key}'"))?;
        element
            .attributes
            .push((key, decode_entities(&value[1..1 + end])));
        rest = &value[end + 2..];
    }
}

fn decode_entities(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Numbers separated by commas and/or white space.
pub(super) fn parse_numbers(s: &str) -> Option<Vec<f32>> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().ok())
        .collect()
}

/// "r, g, b" or one grey value.
pub(super) fn parse_colour(s: &str) -> Option<Vec3> {
    match parse_numbers(s)?[..] {
        [v] => Some(Vec3::splat(v)),
        [r, g, b] => Some(Vec3::new(r, g, b)),
        _ => None,
    }
}

pub(super) fn parse_vec3_attribute(e: &Element, name: &str) -> Option<Vec3> {
    parse_numbers(e.attribute(name)?).and_then(|v| match v[..] {
        [x, y, z] => Some(Vec3::new(x, y, z)),
        _ => None,
    })
}
