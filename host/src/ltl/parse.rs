//! Parser for LTL in Spot's syntax.
//!
//! Precedence, loosest first (as Spot): `->` `<->` (right associative), `|`, `&`,
//! `U R W M` (right associative), then the prefix operators `! X WX F G [] <>`.
//! Chains of `&` / `|` become one n-ary node, so a long flat conjunction does not
//! deepen the tree; every other nesting counts against [`MAX_DEPTH`].

use super::LtlError;

/// Deepest nesting of operators and parentheses accepted. Every pass over a formula
/// recurses on its structure; the cap keeps that far inside a 2 MiB thread stack.
pub const MAX_DEPTH: usize = 200;

/// Index of a node of a [`Formula`] (see [`Formula::node`]).
pub type AstId = u32;

/// A parsed formula node, before negation normal form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ast {
    True,
    False,
    /// A proposition: index into [`Formula::props`].
    Prop(u32),
    Not(AstId),
    /// Strong next: a next position exists and the operand holds there.
    X(AstId),
    /// Weak next: if a next position exists, the operand holds there.
    WX(AstId),
    F(AstId),
    G(AstId),
    And(Vec<AstId>),
    Or(Vec<AstId>),
    Implies(AstId, AstId),
    Equiv(AstId, AstId),
    U(AstId, AstId),
    R(AstId, AstId),
    W(AstId, AstId),
    M(AstId, AstId),
}

/// A proposition as written in the formula.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PropRef {
    pub name: String,
    /// 1-based character column of its first occurrence.
    pub column: usize,
}

/// A parsed formula: an arena of nodes, its root and its propositions in order of
/// first appearance (Spot's AP order).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Formula {
    text: String,
    nodes: Vec<Ast>,
    root: AstId,
    props: Vec<PropRef>,
}

impl Formula {
    /// The text it was parsed from.
    pub fn text(&self) -> &str {
        &self.text
    }
    pub fn root(&self) -> AstId {
        self.root
    }
    /// Node `id`; ids inside a parsed formula are always valid.
    pub fn node(&self, id: AstId) -> &Ast {
        &self.nodes[id as usize]
    }
    pub fn num_nodes(&self) -> usize {
        self.nodes.len()
    }
    /// Propositions in order of first appearance.
    pub fn props(&self) -> &[PropRef] {
        &self.props
    }

    /// Proposition names in order of first appearance.
    pub fn prop_names(&self) -> Vec<&str> {
        self.props.iter().map(|p| p.name.as_str()).collect()
    }

    /// For each of the formula's propositions, its index (label bit) in `names`.
    /// A proposition missing from `names` is an error naming it and its column.
    pub fn bind(&self, names: &[&str]) -> Result<Vec<u8>, LtlError> {
        if names.len() > auvplan_core::capacity::MAX_PROPS {
            return Err(LtlError::TooManyProps {
                count: names.len(),
                limit: auvplan_core::capacity::MAX_PROPS,
            });
        }
        self.props
            .iter()
            .map(|p| {
                names
                    .iter()
                    .position(|n| *n == p.name)
                    .map(|i| i as u8)
                    .ok_or_else(|| LtlError::UnknownProp {
                        input: self.text.clone(),
                        name: p.name.clone(),
                        column: p.column,
                        known: names.iter().map(|s| s.to_string()).collect(),
                    })
            })
            .collect()
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Tok {
    True,
    False,
    Ident(String),
    Not,
    And,
    Or,
    Implies,
    Equiv,
    X,
    WX,
    F,
    G,
    U,
    R,
    W,
    M,
    LParen,
    RParen,
    /// A character no token starts with.
    Bad(char),
    End,
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::True => "'true'".into(),
            Tok::False => "'false'".into(),
            Tok::Ident(s) => format!("proposition '{s}'"),
            Tok::Not => "'!'".into(),
            Tok::And => "'&'".into(),
            Tok::Or => "'|'".into(),
            Tok::Implies => "'->'".into(),
            Tok::Equiv => "'<->'".into(),
            Tok::X => "'X'".into(),
            Tok::WX => "'WX'".into(),
            Tok::F => "'F'".into(),
            Tok::G => "'G'".into(),
            Tok::U => "'U'".into(),
            Tok::R => "'R'".into(),
            Tok::W => "'W'".into(),
            Tok::M => "'M'".into(),
            Tok::LParen => "'('".into(),
            Tok::RParen => "')'".into(),
            Tok::Bad(c) => format!("unexpected character {c:?}"),
            Tok::End => "the end of the formula".into(),
        }
    }
}

/// Tokens with their 1-based character columns; always ends with `End`.
fn lex(text: &str) -> Vec<(Tok, usize)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let col = i + 1;
        let at = |k: usize| chars.get(i + k).copied();
        let (tok, len) = match c {
            c if c.is_whitespace() => {
                i += 1;
                continue;
            }
            '!' => (Tok::Not, 1),
            '&' => (Tok::And, if at(1) == Some('&') { 2 } else { 1 }),
            '|' => (Tok::Or, if at(1) == Some('|') { 2 } else { 1 }),
            '-' if at(1) == Some('>') => (Tok::Implies, 2),
            '<' if at(1) == Some('-') && at(2) == Some('>') => (Tok::Equiv, 3),
            '<' if at(1) == Some('>') => (Tok::F, 2),
            '[' if at(1) == Some(']') => (Tok::G, 2),
            '(' => (Tok::LParen, 1),
            ')' => (Tok::RParen, 1),
            '1' => (Tok::True, 1),
            '0' => (Tok::False, 1),
            'X' => (Tok::X, 1),
            // `WX` written together is weak next; `W X` with a space is W then X.
            'W' if at(1) == Some('X') => (Tok::WX, 2),
            'W' => (Tok::W, 1),
            'F' => (Tok::F, 1),
            'G' => (Tok::G, 1),
            'U' => (Tok::U, 1),
            'R' => (Tok::R, 1),
            'M' => (Tok::M, 1),
            'a'..='z' | '_' => {
                let mut j = i + 1;
                while j < chars.len() && matches!(chars[j], 'a'..='z' | '0'..='9' | '_') {
                    j += 1;
                }
                let word: String = chars[i..j].iter().collect();
                let tok = match word.as_str() {
                    "true" => Tok::True,
                    "false" => Tok::False,
                    _ => Tok::Ident(word),
                };
                (tok, j - i)
            }
            other => (Tok::Bad(other), 1),
        };
        out.push((tok, col));
        i += len;
    }
    out.push((Tok::End, chars.len() + 1));
    out
}

const OPERAND: &str =
    "an operand: a proposition, 'true', 'false', '(' or a prefix operator (! X WX F G [] <>)";

struct Parser<'t> {
    text: &'t str,
    toks: Vec<(Tok, usize)>,
    pos: usize,
    depth: usize,
    nodes: Vec<Ast>,
    props: Vec<PropRef>,
}

/// Parses `text` into a [`Formula`]. Never panics; errors name the column and what
/// was expected there.
pub fn parse(text: &str) -> Result<Formula, LtlError> {
    let mut p = Parser {
        text,
        toks: lex(text),
        pos: 0,
        depth: 0,
        nodes: Vec::new(),
        props: Vec::new(),
    };
    let root = p.implication()?;
    if *p.peek() != Tok::End {
        return Err(p.expected("a binary operator (& | -> <-> U R W M) or the end of the formula"));
    }
    Ok(Formula {
        text: text.to_string(),
        nodes: p.nodes,
        root,
        props: p.props,
    })
}

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        self.toks.get(self.pos).map_or(&Tok::End, |t| &t.0)
    }

    fn column(&self) -> usize {
        self.toks
            .get(self.pos)
            .map_or(self.text.chars().count() + 1, |t| t.1)
    }

    fn bump(&mut self) {
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
    }

    fn expected(&self, what: &str) -> LtlError {
        LtlError::Parse {
            input: self.text.to_string(),
            column: self.column(),
            expected: what.to_string(),
            found: self.peek().describe(),
        }
    }

    fn push(&mut self, a: Ast) -> AstId {
        self.nodes.push(a);
        (self.nodes.len() - 1) as AstId
    }

    /// Parses one nesting level deeper: every operand of a prefix or right-associative
    /// operator and every parenthesis passes through here, so the depth is bounded.
    fn nested(&mut self, f: fn(&mut Self) -> Result<AstId, LtlError>) -> Result<AstId, LtlError> {
        if self.depth >= MAX_DEPTH {
            return Err(LtlError::Parse {
                input: self.text.to_string(),
                column: self.column(),
                expected: format!("at most {MAX_DEPTH} nested operators (MAX_DEPTH)"),
                found: "deeper nesting".into(),
            });
        }
        self.depth += 1;
        let r = f(self);
        self.depth -= 1;
        r
    }

    fn implication(&mut self) -> Result<AstId, LtlError> {
        let lhs = self.disjunction()?;
        let make: Option<fn(AstId, AstId) -> Ast> = match self.peek() {
            Tok::Implies => Some(Ast::Implies),
            Tok::Equiv => Some(Ast::Equiv),
            _ => None,
        };
        Ok(match make {
            Some(make) => {
                self.bump();
                let rhs = self.nested(Self::implication)?;
                self.push(make(lhs, rhs))
            }
            None => lhs,
        })
    }

    fn disjunction(&mut self) -> Result<AstId, LtlError> {
        let first = self.conjunction()?;
        let mut ops = vec![first];
        while *self.peek() == Tok::Or {
            self.bump();
            ops.push(self.conjunction()?);
        }
        Ok(if ops.len() == 1 {
            first
        } else {
            self.push(Ast::Or(ops))
        })
    }

    fn conjunction(&mut self) -> Result<AstId, LtlError> {
        let first = self.binary_temporal()?;
        let mut ops = vec![first];
        while *self.peek() == Tok::And {
            self.bump();
            ops.push(self.binary_temporal()?);
        }
        Ok(if ops.len() == 1 {
            first
        } else {
            self.push(Ast::And(ops))
        })
    }

    fn binary_temporal(&mut self) -> Result<AstId, LtlError> {
        let lhs = self.prefix()?;
        let make: Option<fn(AstId, AstId) -> Ast> = match self.peek() {
            Tok::U => Some(Ast::U),
            Tok::R => Some(Ast::R),
            Tok::W => Some(Ast::W),
            Tok::M => Some(Ast::M),
            _ => None,
        };
        Ok(match make {
            Some(make) => {
                self.bump();
                let rhs = self.nested(Self::binary_temporal)?;
                self.push(make(lhs, rhs))
            }
            None => lhs,
        })
    }

    fn prefix(&mut self) -> Result<AstId, LtlError> {
        let make: Option<fn(AstId) -> Ast> = match self.peek() {
            Tok::Not => Some(Ast::Not),
            Tok::X => Some(Ast::X),
            Tok::WX => Some(Ast::WX),
            Tok::F => Some(Ast::F),
            Tok::G => Some(Ast::G),
            _ => None,
        };
        match make {
            Some(make) => {
                self.bump();
                let a = self.nested(Self::prefix)?;
                Ok(self.push(make(a)))
            }
            None => self.primary(),
        }
    }

    fn primary(&mut self) -> Result<AstId, LtlError> {
        let col = self.column();
        match self.peek().clone() {
            Tok::True => {
                self.bump();
                Ok(self.push(Ast::True))
            }
            Tok::False => {
                self.bump();
                Ok(self.push(Ast::False))
            }
            Tok::Ident(name) => {
                self.bump();
                let k = match self.props.iter().position(|p| p.name == name) {
                    Some(k) => k,
                    None => {
                        self.props.push(PropRef { name, column: col });
                        self.props.len() - 1
                    }
                };
                Ok(self.push(Ast::Prop(k as u32)))
            }
            Tok::LParen => {
                self.bump();
                let inner = self.nested(Self::implication)?;
                if *self.peek() != Tok::RParen {
                    return Err(self.expected(&format!(
                        "')' closing the '(' at column {col}, or a binary operator"
                    )));
                }
                self.bump();
                Ok(inner)
            }
            _ => Err(self.expected(OPERAND)),
        }
    }
}

impl Formula {
    /// The formula's top-level conjuncts: the operands of its root `&` (nested `&`s
    /// flattened), or the root alone.
    pub fn conjuncts(&self) -> Vec<AstId> {
        let mut out = Vec::new();
        let mut stack = vec![self.root];
        while let Some(id) = stack.pop() {
            match self.node(id) {
                Ast::And(xs) => stack.extend(xs.iter().rev().copied()),
                _ => out.push(id),
            }
        }
        out
    }

    /// The propositions (indices into [`Formula::props`]) under `id`, as a bit mask.
    pub fn props_under(&self, id: AstId) -> u64 {
        let mut mask = 0u64;
        let mut stack = vec![id];
        while let Some(id) = stack.pop() {
            match self.node(id) {
                Ast::True | Ast::False => {}
                Ast::Prop(p) => mask |= 1u64.checked_shl(*p).unwrap_or(0),
                Ast::Not(a) | Ast::X(a) | Ast::WX(a) | Ast::F(a) | Ast::G(a) => stack.push(*a),
                Ast::And(xs) | Ast::Or(xs) => stack.extend(xs.iter().copied()),
                Ast::Implies(a, b)
                | Ast::Equiv(a, b)
                | Ast::U(a, b)
                | Ast::R(a, b)
                | Ast::W(a, b)
                | Ast::M(a, b) => stack.extend([*a, *b]),
            }
        }
        mask
    }

    /// The conjunction of `ids` (nodes of this formula) as a formula of its own, over
    /// the same propositions (so it binds to the same label bits).
    pub fn conjunction_of(&self, ids: &[AstId]) -> Formula {
        let mut nodes = self.nodes.clone();
        let root = match ids {
            [one] => *one,
            _ => {
                nodes.push(Ast::And(ids.to_vec()));
                (nodes.len() - 1) as AstId
            }
        };
        Formula {
            text: self.text.clone(),
            nodes,
            root,
            props: self.props.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn col(text: &str) -> (usize, String) {
        match parse(text) {
            Err(LtlError::Parse {
                column, expected, ..
            }) => (column, expected),
            other => panic!("expected a parse error for {text:?}, got {other:?}"),
        }
    }

    #[test]
    fn precedence_follows_spot() {
        let f = parse("F a & G b -> c U d U e | !f").unwrap();
        // Top is ->, its left an &, its right an |.
        let Ast::Implies(l, r) = f.node(f.root()) else {
            panic!()
        };
        assert!(matches!(f.node(*l), Ast::And(v) if v.len() == 2));
        let Ast::Or(v) = f.node(*r) else { panic!() };
        // c U (d U e): right associative.
        let Ast::U(_, du) = f.node(v[0]) else {
            panic!()
        };
        assert!(matches!(f.node(*du), Ast::U(..)));
        assert_eq!(f.prop_names(), ["a", "b", "c", "d", "e", "f"]);
    }

    #[test]
    fn aliases_and_doubled_operators() {
        for t in ["[]<>a && b || c", "G F a & b | c", "GFa&b|c"] {
            let f = parse(t).unwrap();
            assert!(matches!(f.node(f.root()), Ast::Or(_)), "{t}");
        }
        let f = parse("WX a").unwrap();
        assert!(matches!(f.node(f.root()), Ast::WX(_)));
        let f = parse("a W X b").unwrap();
        assert!(matches!(f.node(f.root()), Ast::W(..)));
    }

    #[test]
    fn errors_name_column_and_expectation() {
        assert_eq!(col("F a & )").0, 7);
        assert!(col("F a & )").1.starts_with("an operand"));
        assert_eq!(col("(a | b").0, 7);
        assert!(col("(a | b").1.contains("')'"));
        assert_eq!(col("a b").0, 3);
        assert_eq!(col("a # b").0, 3);
        assert_eq!(col("").0, 1);
        assert_eq!(col("aB").0, 2);
        assert_eq!(col("é & Ü").0, 1);
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let deep = "(".repeat(100_000) + "a" + &")".repeat(100_000);
        assert!(col(&deep).1.contains("MAX_DEPTH"));
        let deep = "!".repeat(100_000) + "a";
        assert!(col(&deep).1.contains("MAX_DEPTH"));
        let deep = "a U ".repeat(100_000) + "a";
        assert!(col(&deep).1.contains("MAX_DEPTH"));
        // A long flat conjunction is fine.
        let flat = vec!["a"; 10_000].join(" & ");
        assert!(parse(&flat).is_ok());
    }
}
