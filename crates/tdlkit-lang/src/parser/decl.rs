//! Declarations: properties (with their formulas), processes, and leaf arguments.

use super::{PResult, Parser, DECL_KEYWORDS, MAX_DEPTH};
use crate::ast::{
    Arg, ArgKind, Atom, Decl, DeclKind, EventClass, Formula, FormulaKind, Ident, Order, Param,
    Process, PropBody, Property,
};
use crate::diag::{codes, Diagnostic};
use crate::lexer::{ident_text, string_value};
use crate::span::Span;
use crate::token::TokenKind;

impl Parser<'_> {
    // ---- properties ---------------------------------------------------------------------

    pub(super) fn property(&mut self) -> PResult<Property> {
        let kw = self.bump();
        let name = self.ident("a property name")?;
        self.expect(
            TokenKind::Eq,
            "a property reads `property Name = never (GoTo && Servo);`",
        )?;
        self.depth = 0;
        self.reported_deep = false;
        let t = self.peek();
        let body = if self.is_kw(t, "never") {
            self.bump();
            let what = self.formula()?;
            let t = self.peek();
            let order = if self.is_kw(t, "after") || self.is_kw(t, "before") {
                self.bump();
                let o = if self.text(t) == "after" {
                    Order::After
                } else {
                    Order::Before
                };
                Some((o, self.formula()?))
            } else {
                None
            };
            PropBody::Never { what, order }
        } else if self.is_kw(t, "always") {
            self.bump();
            let what = self.formula()?;
            let then = if self.eat(TokenKind::Arrow).is_some() {
                Some(self.formula()?)
            } else {
                None
            };
            PropBody::Always { what, then }
        } else if self.is_kw(t, "eventually") {
            self.bump();
            let goal = self.formula()?;
            let t = self.peek();
            let unless = if self.is_kw(t, "unless") {
                self.bump();
                Some(self.formula()?)
            } else {
                None
            };
            PropBody::Eventually { goal, unless }
        } else {
            self.expected(
                "`never`, `always` or `eventually`",
                "a property is `never F`, `never E after F`, `never E before F`, `always F`, `always E -> G` or `eventually G unless E`",
            );
            return Err(());
        };
        self.end_of_decl("property")?;
        Ok(Property {
            name,
            body,
            span: kw.span.merge(Span::point(self.prev_end())),
        })
    }

    fn formula(&mut self) -> PResult<Formula> {
        let first = self.f_and()?;
        if !matches!(self.kind(), TokenKind::Bar | TokenKind::Bar2) {
            return Ok(first);
        }
        let mut v = vec![first];
        while self.eat(TokenKind::Bar).is_some() || self.eat(TokenKind::Bar2).is_some() {
            v.push(self.f_and()?);
        }
        let span = v[0].span.merge(v[v.len() - 1].span);
        Ok(Formula {
            kind: FormulaKind::Or(v),
            span,
            parens: false,
        })
    }

    fn f_and(&mut self) -> PResult<Formula> {
        let first = self.f_unary()?;
        if !self.at(TokenKind::AndAnd) {
            return Ok(first);
        }
        let mut v = vec![first];
        while self.eat(TokenKind::AndAnd).is_some() {
            v.push(self.f_unary()?);
        }
        let span = v[0].span.merge(v[v.len() - 1].span);
        Ok(Formula {
            kind: FormulaKind::And(v),
            span,
            parens: false,
        })
    }

    fn f_unary(&mut self) -> PResult<Formula> {
        let t = self.peek();
        if self.depth >= MAX_DEPTH && matches!(t.kind, TokenKind::Bang | TokenKind::LParen) {
            self.too_deep(t.span);
            return Err(());
        }
        match t.kind {
            TokenKind::Bang => {
                self.bump();
                self.depth += 1;
                let inner = self.f_unary();
                self.depth -= 1;
                let inner = inner?;
                let span = t.span.merge(inner.span);
                Ok(Formula {
                    kind: FormulaKind::Not(Box::new(inner)),
                    span,
                    parens: false,
                })
            }
            TokenKind::LParen => {
                self.bump();
                self.depth += 1;
                let inner = self.formula();
                self.depth -= 1;
                let mut inner = inner?;
                let close = self.expect(TokenKind::RParen, "close the formula with `)`")?;
                inner.span = t.span.merge(close.span);
                inner.parens = true;
                Ok(inner)
            }
            _ => {
                let base = self.ident("a process, instance, event or state name")?;
                let mut slots = Vec::new();
                let mut end = base.span;
                while self.eat(TokenKind::LBracket).is_some() {
                    let n =
                        self.expect(TokenKind::Number, "a copy slot is a number: `GoTo1[2]`")?;
                    match self.text(n).parse::<u32>() {
                        Ok(j) => slots.push(j),
                        Err(_) => {
                            self.error(
                                Diagnostic::error(codes::SYNTAX, "a copy slot is a whole number")
                                    .with_label(self.file, n.span, "not a slot number")
                                    .with_help("write e.g. `GoTo1[2]`"),
                            );
                            return Err(());
                        }
                    }
                    end = self
                        .expect(TokenKind::RBracket, "close the slot with `]`")?
                        .span;
                }
                let member = if self.eat(TokenKind::Dot).is_some() {
                    let m = self.ident("a state or event name after `.`")?;
                    end = m.span;
                    Some(m)
                } else {
                    None
                };
                Ok(Formula {
                    span: base.span.merge(end),
                    kind: FormulaKind::Atom(Atom {
                        base,
                        slots,
                        member,
                    }),
                    parens: false,
                })
            }
        }
    }

    // ---- processes ----------------------------------------------------------------------

    pub(super) fn process(&mut self) -> PResult<Process> {
        let kw = self.bump();
        let name = self.ident("a process name")?;
        let mut params = Vec::new();
        if self.eat(TokenKind::LParen).is_some() {
            if !self.at(TokenKind::RParen) {
                loop {
                    let pname = self.ident("a parameter name")?;
                    let variadic = self.eat(TokenKind::Ellipsis).is_some();
                    let default = if self.eat(TokenKind::Eq).is_some() {
                        Some(self.arg()?)
                    } else {
                        None
                    };
                    params.push(Param {
                        name: pname,
                        default,
                        variadic,
                    });
                    if self.eat(TokenKind::Comma).is_none() {
                        break;
                    }
                }
            }
            self.expect(TokenKind::RParen, "close the parameter list with `)`")?;
        }
        self.expect(
            TokenKind::LBrace,
            "a process body is `{ initial S; A -e-> B; success S; failure S; }`",
        )?;
        let mut decls = Vec::new();
        loop {
            match self.kind() {
                TokenKind::RBrace => {
                    self.bump();
                    break;
                }
                TokenKind::Eof => {
                    self.expected("`}`", "close the process body with `}`");
                    break;
                }
                _ if self.is_decl_start(self.pos)
                    && !DECL_KEYWORDS.contains(&self.text(self.peek())) =>
                {
                    self.expected(
                        "`}`",
                        "close the process body with `}` before the next declaration",
                    );
                    break;
                }
                _ => {}
            }
            match self.decl() {
                Ok(d) => decls.push(d),
                Err(()) => {
                    // Resynchronise at the next `;` or `}` of this body.
                    while !matches!(
                        self.kind(),
                        TokenKind::Semi | TokenKind::RBrace | TokenKind::Eof
                    ) && !self.is_decl_start(self.pos)
                    {
                        self.bump();
                    }
                    self.eat(TokenKind::Semi);
                }
            }
        }
        Ok(Process {
            name,
            params,
            decls,
            span: kw.span.merge(Span::point(self.prev_end())),
        })
    }

    pub(super) fn ident_list(&mut self, what: &str) -> PResult<Vec<Ident>> {
        let mut v = vec![self.ident(what)?];
        while self.eat(TokenKind::Comma).is_some() {
            v.push(self.ident(what)?);
        }
        Ok(v)
    }

    fn decl(&mut self) -> PResult<Decl> {
        let t = self.peek();
        let start = t.span;
        if t.kind == TokenKind::Ident && self.kind_at(1) != TokenKind::Minus {
            let kind = match self.text(t) {
                "initial" => Some((true, None)),
                "success" => Some((false, Some(0))),
                "failure" => Some((false, Some(1))),
                "shared" => Some((false, Some(2))),
                "global" => Some((false, Some(3))),
                "events" => Some((false, Some(4))),
                "controllable" => Some((false, Some(5))),
                "uncontrollable" => Some((false, Some(6))),
                _ => None,
            };
            if let Some((is_initial, which)) = kind {
                self.bump();
                let what = if is_initial || which.unwrap_or(0) < 2 {
                    "a state name"
                } else {
                    "an event name"
                };
                let list = self.ident_list(what)?;
                self.expect(TokenKind::Semi, "end the declaration with `;`")?;
                let kind = match which {
                    None => DeclKind::Initial(list),
                    Some(0) => DeclKind::Success(list),
                    Some(1) => DeclKind::Failure(list),
                    Some(2) => DeclKind::Events(EventClass::Shared, list),
                    Some(3) => DeclKind::Events(EventClass::Global, list),
                    Some(4) => DeclKind::Events(EventClass::Local, list),
                    Some(5) => DeclKind::Events(EventClass::Controllable, list),
                    _ => DeclKind::Events(EventClass::Uncontrollable, list),
                };
                return Ok(Decl {
                    kind,
                    span: start.merge(Span::point(self.prev_end())),
                });
            }
        }
        if t.kind != TokenKind::Ident {
            self.expected(
                "a declaration or a transition",
                "inside a process: `initial S;`, `A -e-> B;`, `success S;`, `failure S;`, `shared e;`, …",
            );
            return Err(());
        }
        let from = self.ident("a state name")?;
        self.expect(TokenKind::Minus, "a transition reads `A -event-> B;`")?;
        let event = if self.eat(TokenKind::Epsilon).is_some() {
            None
        } else {
            let e = self.ident("an event name (or `eps`, `ε`)")?;
            if e.name == "eps" {
                None
            } else {
                Some(e)
            }
        };
        self.expect(
            TokenKind::Arrow,
            "a transition reads `A -event-> B;` (no space inside `->`)",
        )?;
        let to = self.ident("a state name")?;
        self.expect(TokenKind::Semi, "end the transition with `;`")?;
        Ok(Decl {
            kind: DeclKind::Transition { from, event, to },
            span: start.merge(Span::point(self.prev_end())),
        })
    }

    // ---- arguments ----------------------------------------------------------------------

    fn number(&mut self) -> PResult<(String, Span)> {
        let minus = self.eat(TokenKind::Minus);
        match self.eat(TokenKind::Number) {
            Some(n) => {
                let span = minus.map(|m| m.span.merge(n.span)).unwrap_or(n.span);
                let text = if minus.is_some() {
                    format!("-{}", self.text(n))
                } else {
                    self.text(n).to_owned()
                };
                Ok((text, span))
            }
            None => {
                self.expected("a number", "");
                Err(())
            }
        }
    }

    pub(super) fn arg(&mut self) -> PResult<Arg> {
        let t = self.peek();
        match t.kind {
            TokenKind::Number | TokenKind::Minus => {
                let (n, span) = self.number()?;
                Ok(Arg {
                    kind: ArgKind::Number(n),
                    span,
                })
            }
            TokenKind::Str => {
                self.bump();
                Ok(Arg {
                    kind: ArgKind::Str(string_value(self.src, t.span)),
                    span: t.span,
                })
            }
            TokenKind::Ident => {
                self.bump();
                Ok(Arg {
                    kind: ArgKind::Ident(ident_text(self.src, t.span)),
                    span: t.span,
                })
            }
            TokenKind::LParen => {
                self.bump();
                let mut cs = vec![self.number()?.0];
                self.expect(TokenKind::Comma, "a point reads `(x, y)`")?;
                cs.push(self.number()?.0);
                while self.eat(TokenKind::Comma).is_some() {
                    cs.push(self.number()?.0);
                }
                let close = self.expect(TokenKind::RParen, "a point reads `(x, y)`")?;
                Ok(Arg {
                    kind: ArgKind::Point(cs),
                    span: t.span.merge(close.span),
                })
            }
            _ => {
                self.expected(
                    "an argument",
                    "arguments are numbers, points `(x, y)`, strings or names",
                );
                Err(())
            }
        }
    }
}
