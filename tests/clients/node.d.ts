// The two Node globals session.ts uses, so the check needs no @types/node.
declare const process: { argv: string[]; exit(code: number): never };
