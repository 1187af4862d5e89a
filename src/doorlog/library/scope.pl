% library(scope) for doorlog: load with  :- use_module(library(scope)).
%
% Scope:Goal calls Goal among the clauses written Scope:Head (that much needs no
% library).  With this library, as with ProbLog's:
%   - a scope applies to a conjunction:       s1:(a, b)  is  s1:a, s1:b;
%   - a list of scopes names each of them:    [s1, s2]:a  is  s1:a ; s2:a;
%   - a goal also has its definition outside the scopes (builtins included):
%     s1:length(L, N) is length(L, N), and s1:a holds where a does.
:- use_module(library(lists)).

Scope:(A, B) :- nonvar(A), Scope:A, Scope:B.
Scopes:Goal :- nonvar(Scopes), Scopes = [_|_], nonvar(Goal), member(Scope, Scopes),
    Scope:Goal.
_:Goal :- nonvar(Goal), Goal \= (_, _), Goal \= _:_, try_call(Goal).
