//! Task expressions: the operator chains by precedence (SPEC §2), binders, groups, leaves,
//! and the error recovery that skips a broken operand.

use super::{Parser, MAX_DEPTH};
use crate::ast::{BinOp, BindOp, Expr, ExprKind, Ident, Leaf};
use crate::diag::codes;
use crate::lexer::ident_text;
use crate::span::Span;
use crate::token::TokenKind;

impl Parser<'_> {
    // ---- expressions --------------------------------------------------------------------

    pub(super) fn expr(&mut self) -> Expr {
        self.seq()
    }

    /// Whether the `;` at the cursor ends the task instead of sequencing.
    fn semi_ends_task(&self) -> bool {
        matches!(self.kind_at(1), TokenKind::Eof | TokenKind::RBrace)
            || self.is_decl_start(self.pos + 1)
    }

    fn chain(&mut self, op: BinOp, tok: TokenKind, next: fn(&mut Self) -> Expr) -> Expr {
        let first = next(self);
        if !self.at(tok) || (tok == TokenKind::Semi && self.semi_ends_task()) {
            return first;
        }
        let mut operands = vec![first];
        while self.at(tok) && !(tok == TokenKind::Semi && self.semi_ends_task()) {
            self.bump();
            operands.push(next(self));
        }
        let span = operands[0].span.merge(operands[operands.len() - 1].span);
        Expr {
            kind: ExprKind::Chain { op, operands },
            span,
            parens: false,
        }
    }

    /// The loosest level: `;` and `?` (SPEC §2, *precedence*), left-associative. A run of one
    /// operator is one chain; where the operator changes, the chain so far becomes the
    /// left operand of the next one (`A ; B ? C` is `(A ; B) ? C`). Each change nests one
    /// level deeper, so the changes count towards [`MAX_DEPTH`] as parentheses do (`E0005`
    /// beyond it; the rest of the run is then kept flat, since the task is rejected).
    fn seq(&mut self) -> Expr {
        let mut acc = self.par();
        let mut levels = 0usize;
        loop {
            let op = match self.kind() {
                TokenKind::Semi if !self.semi_ends_task() => BinOp::Seq,
                TokenKind::Question => BinOp::Fallback,
                _ => return acc,
            };
            let op_tok = self.bump();
            let next = self.par();
            let span = acc.span.merge(next.span);
            let changes =
                !matches!(&acc.kind, ExprKind::Chain { op: o, .. } if *o == op && !acc.parens);
            if changes && matches!(acc.kind, ExprKind::Chain { .. }) {
                levels += 1;
                if self.depth + levels >= MAX_DEPTH {
                    self.too_deep(op_tok.span);
                    if let ExprKind::Chain { operands, .. } = &mut acc.kind {
                        operands.push(next);
                        acc.span = span;
                        continue;
                    }
                }
            }
            match &mut acc.kind {
                ExprKind::Chain { op: o, operands } if *o == op && !acc.parens => {
                    operands.push(next);
                    acc.span = span;
                }
                _ => {
                    acc = Expr {
                        kind: ExprKind::Chain {
                            op,
                            operands: vec![acc, next],
                        },
                        span,
                        parens: false,
                    };
                }
            }
        }
    }

    fn par(&mut self) -> Expr {
        self.chain(BinOp::Par, TokenKind::Bar2, Self::dis)
    }

    fn dis(&mut self) -> Expr {
        self.chain(BinOp::Dis, TokenKind::Hash, Self::binder)
    }

    fn binder(&mut self) -> Expr {
        let left = self.primary();
        let op = match self.kind() {
            TokenKind::Colon => BindOp::Cond,
            TokenKind::SemiSemi => BindOp::SyncRec,
            TokenKind::ColonColon => BindOp::AsyncRec,
            _ => return left,
        };
        let op_tok = self.bump();
        let right = if self.depth >= MAX_DEPTH {
            self.too_deep(op_tok.span);
            self.skip_operand();
            Expr {
                kind: ExprKind::Error,
                span: Span::new(op_tok.span.end, self.prev_end()),
                parens: false,
            }
        } else {
            self.depth += 1;
            let r = self.binder();
            self.depth -= 1;
            r
        };
        let span = left.span.merge(right.span);
        Expr {
            kind: ExprKind::Binder {
                op,
                left: Box::new(left),
                right: Box::new(right),
            },
            span,
            parens: false,
        }
    }

    /// Skips to the end of the current operand (the next `#`, `||`, `;`, `?` or `)` outside
    /// parentheses), iteratively.
    fn skip_operand(&mut self) {
        let mut depth = 0usize;
        loop {
            match self.kind() {
                TokenKind::Eof => return,
                TokenKind::LParen => depth += 1,
                TokenKind::RParen if depth == 0 => return,
                TokenKind::RParen => depth -= 1,
                TokenKind::Hash | TokenKind::Bar2 | TokenKind::Semi | TokenKind::Question
                    if depth == 0 =>
                {
                    return
                }
                TokenKind::Semi if self.semi_ends_task() => return,
                _ => {}
            }
            self.bump();
        }
    }

    /// Skips a parenthesised group whose `(` is at the cursor, iteratively.
    fn skip_group(&mut self) {
        let mut depth = 0usize;
        loop {
            match self.kind() {
                TokenKind::Eof => return,
                TokenKind::LParen => depth += 1,
                TokenKind::RParen => {
                    depth -= 1;
                    if depth == 0 {
                        self.bump();
                        return;
                    }
                }
                TokenKind::Semi if self.semi_ends_task() => return,
                _ => {}
            }
            self.bump();
        }
    }

    fn primary(&mut self) -> Expr {
        let t = self.peek();
        match t.kind {
            TokenKind::Ident => self.leaf(),
            TokenKind::LParen => {
                if self.depth >= MAX_DEPTH {
                    self.too_deep(t.span);
                    self.skip_group();
                    return Expr {
                        kind: ExprKind::Error,
                        span: t.span.merge(Span::point(self.prev_end())),
                        parens: true,
                    };
                }
                self.bump();
                self.depth += 1;
                let mut e = self.expr();
                self.depth -= 1;
                match self.eat(TokenKind::RParen) {
                    Some(close) => {
                        e.span = t.span.merge(close.span);
                    }
                    None => {
                        self.expected("`)`", "");
                        if let Some(d) = self.diags.last_mut() {
                            if d.code == codes::SYNTAX {
                                d.labels.push(crate::diag::Label {
                                    file: self.file,
                                    span: t.span,
                                    text: "to close this `(`".into(),
                                    primary: false,
                                });
                            }
                        }
                        e.span = t.span.merge(Span::point(self.prev_end()));
                        e.kind = ExprKind::Error;
                    }
                }
                e.parens = true;
                e
            }
            _ => {
                self.expected("a process, a task or `(`", "");
                let span = if t.kind == TokenKind::Eof {
                    Span::point(self.prev_end())
                } else {
                    t.span
                };
                // Consume tokens that cannot continue an expression, so recovery moves on.
                if !matches!(
                    t.kind,
                    TokenKind::Semi
                        | TokenKind::RParen
                        | TokenKind::Eof
                        | TokenKind::Hash
                        | TokenKind::Bar2
                        | TokenKind::Question
                ) {
                    self.bump();
                }
                Expr {
                    kind: ExprKind::Error,
                    span,
                    parens: false,
                }
            }
        }
    }

    fn leaf(&mut self) -> Expr {
        let t = self.bump();
        let name = Ident {
            name: ident_text(self.src, t.span),
            span: t.span,
        };
        let mut ok = true;
        let args = if self.at(TokenKind::LParen) {
            self.bump();
            let mut args = Vec::new();
            if !self.at(TokenKind::RParen) {
                loop {
                    match self.arg() {
                        Ok(a) => args.push(a),
                        Err(()) => {
                            ok = false;
                            break;
                        }
                    }
                    if self.eat(TokenKind::Comma).is_none() {
                        break;
                    }
                }
            }
            if ok
                && self
                    .expect(TokenKind::RParen, "close the argument list with `)`")
                    .is_err()
            {
                ok = false;
            }
            if !ok {
                // Skip the rest of the argument list.
                while !matches!(
                    self.kind(),
                    TokenKind::RParen | TokenKind::Semi | TokenKind::Eof
                ) {
                    self.bump();
                }
                self.eat(TokenKind::RParen);
            }
            Some(args)
        } else {
            None
        };
        let mut binds = Vec::new();
        if ok && self.eat(TokenKind::Lt).is_some() {
            match self.ident_list("a variable name") {
                Ok(v) => binds = v,
                Err(()) => ok = false,
            }
            if ok
                && self
                    .expect(TokenKind::Gt, "close the binder with `>`")
                    .is_err()
            {
                ok = false;
            }
        }
        let span = t.span.merge(Span::point(self.prev_end()));
        if !ok {
            return Expr {
                kind: ExprKind::Error,
                span,
                parens: false,
            };
        }
        Expr {
            kind: ExprKind::Leaf(Leaf { name, args, binds }),
            span,
            parens: false,
        }
    }
}
